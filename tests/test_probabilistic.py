"""The uncertain block of a case and Monte Carlo run-out over it."""

import csv
import json
import math
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import modules_imported_by
from numpy.testing import assert_allclose
from scipy import stats

import runout
from runout.cli import main
from runout.distributions import LogNormal, Normal, Triangular, Uniform
from runout.probabilistic import CHUNK, QUANTILES, StudyError, monte_carlo, quantile, sample_cases, wilson_interval

CASES = Path(__file__).resolve().parent.parent / "cases"
SPIRAL = {
    "name": "spiral",
    "track": {"spiral": {"a": 200.0, "k": 0.3}},
    "release": {"slope_deg": 45.0},
    "friction": {"phi_deg": 16.7},
}


def with_uncertain(block, document=SPIRAL):
    return runout.case_from_dict({**document, "uncertain": block})


# --- the uncertain block ------------------------------------------------------------------


def test_the_block_is_read_in_order_with_its_distributions():
    case = with_uncertain({
        "friction.mu": {"dist": "normal", "mean": 0.3, "sd": 0.03},
        "release.v0": {"dist": "uniform", "low": 0, "high": 5},
        "g": {"dist": "lognormal", "median": 9.81, "sigma_log": 0.01},
        "track.spiral.k": {"dist": "triangular", "low": 0.2, "mode": 0.3, "high": 0.5},
    })  # fmt: skip
    assert case.uncertain == (
        ("friction.mu", Normal(0.3, 0.03)),
        ("release.v0", Uniform(0.0, 5.0)),
        ("g", LogNormal(9.81, 0.01)),
        ("track.spiral.k", Triangular(0.2, 0.3, 0.5)),
    )


def test_simulate_ignores_the_block():
    case = with_uncertain({"friction.mu": {"dist": "normal", "mean": 0.5, "sd": 0.1}})
    plain = runout.case_from_dict(SPIRAL)
    assert runout.simulate(case).to_dict() == runout.simulate(plain).to_dict()


@pytest.mark.parametrize(
    "block, message",
    [
        (
            {"friction.mu": {"dist": "normall", "mean": 0.3, "sd": 0.03}},
            "uncertain.friction.mu.dist: unknown distribution 'normall'; did you mean 'normal'?"
            " (allowed: normal, uniform, lognormal, triangular)",
        ),
        (
            {"friction.mu": {"dist": "normal", "mean": 0.3, "sd": -0.03}},
            "uncertain.friction.mu.sd: -0.03 is out of range: a standard deviation > 0",
        ),
        (
            {"friction.mu": {"dist": "normal", "mean": 0.3}},
            "uncertain.friction.mu.sd: is required (a standard deviation > 0)",
        ),
        (
            {"friction.mu": {"dist": "uniform", "low": 0.5, "high": 0.1}},
            "uncertain.friction.mu: uniform: needs low < high, got low 0.5 and high 0.1",
        ),
        (
            {"friction.mu": {"dist": "triangular", "low": 0.1, "mode": 0.6, "high": 0.5}},
            "uncertain.friction.mu: triangular: needs low <= mode <= high and low < high, got 0.1, 0.6, 0.5",
        ),
        (
            {"friction.mux": {"dist": "normal", "mean": 0.3, "sd": 0.03}},
            "uncertain.friction.mux: the case cannot take it at its mean 0.3: friction.mux: unknown key;"
            " did you mean 'mu'? (allowed: mu, phi_deg, xi, thickness)",
        ),
        (
            {"friction.mu": {"dist": "normal", "mean": -0.3, "sd": 0.03}},
            "uncertain.friction.mu: the case cannot take it at its mean -0.3: friction.mu: -0.3 is out of range:"
            " a friction coefficient >= 0",
        ),
        ({"name": {"dist": "uniform", "low": 0, "high": 1}}, "uncertain.name: is not a numeric key of the case"),
        (
            {"curvature": {"dist": "uniform", "low": 0, "high": 1}},
            "uncertain.curvature: the case cannot take it at its midpoint 0.5: curvature: must be true or false,"
            " got 0.5",
        ),
        (
            {
                "friction.mu": {"dist": "normal", "mean": 0.3, "sd": 0.03},
                "friction.phi_deg": {"dist": "normal", "mean": 17, "sd": 1},
            },
            "uncertain.friction.mu: stands for the same value as uncertain.friction.phi_deg",
        ),  # fmt: skip
        ({}, "uncertain: must be a mapping of dotted case keys to distributions, got {}"),
    ],
)
def test_bad_blocks_are_refused_naming_the_key(block, message):
    with pytest.raises(runout.CaseError) as error:
        with_uncertain(block)
    assert str(error.value) == f"<dict>: {message}"


# --- draws ---------------------------------------------------------------------------------

DISTRIBUTIONS = [
    ({"dist": "normal", "mean": 0.3, "sd": 0.03}, stats.norm(0.3, 0.03)),
    ({"dist": "uniform", "low": 0.2, "high": 0.4}, stats.uniform(0.2, 0.2)),
    ({"dist": "lognormal", "median": 0.3, "sigma_log": 0.2}, stats.lognorm(0.2, scale=0.3)),
    ({"dist": "triangular", "low": 0.2, "mode": 0.25, "high": 0.4}, stats.triang(0.25, loc=0.2, scale=0.2)),
]


@pytest.mark.parametrize("spec, truth", DISTRIBUTIONS)
def test_draws_follow_the_distribution(spec, truth):
    """Kolmogorov–Smirnov: sup |F_n − F| exceeds 1.949 / √n with probability 0.001."""
    draws, _, redrawn = sample_cases(with_uncertain({"friction.mu": spec}), 2000, seed=11)
    assert redrawn == 0
    values = np.sort(draws[:, 0])
    cdf = truth.cdf(values)
    steps = np.arange(1, values.size + 1) / values.size
    assert max(np.max(steps - cdf), np.max(cdf - (steps - 1.0 / values.size))) < 1.949 / math.sqrt(values.size)


@pytest.mark.parametrize("spec, truth", DISTRIBUTIONS)
def test_a_latin_hypercube_has_one_draw_in_each_stratum(spec, truth):
    draws, _, _ = sample_cases(with_uncertain({"friction.mu": spec}), 500, seed=5, lhs=True)
    strata = np.floor(truth.cdf(draws[:, 0]) * 500 + 1e-9).astype(int)
    assert sorted(strata) == list(range(500))


def test_the_same_seed_gives_the_same_numbers():
    case = with_uncertain({
        "friction.mu": {"dist": "normal", "mean": 0.3, "sd": 0.03},
        "release.slope_deg": {"dist": "triangular", "low": 40, "mode": 45, "high": 50},
    })  # fmt: skip
    first, _, _ = sample_cases(case, 5, seed=2008)
    again, _, _ = sample_cases(case, 5, seed=2008)
    other, _, _ = sample_cases(case, 5, seed=2009)
    assert np.array_equal(first, again)
    assert not np.any(first == other)
    # the draws are quantiles of the uniforms of the first chunk's child of the seed, the block's keys in order
    uniforms = np.random.default_rng(np.random.SeedSequence(2008).spawn(2)[0]).random(10)
    assert uniforms[0] == 0.7226148381937393  # PCG64's stream is integer arithmetic: the same on any machine
    mu = stats.norm(0.3, 0.03).ppf(uniforms[:5])
    slope = stats.triang(0.5, loc=40, scale=10).ppf(uniforms[5:])
    assert_allclose(first, np.column_stack([mu, slope]), rtol=1e-14)


def test_each_chunk_of_samples_draws_from_its_own_child_of_the_seed():
    """Chunk i of CHUNK samples draws from the i-th of SeedSequence(seed).spawn(chunks + 1), whatever
    the other chunks are: the first CHUNK samples of a larger study are those of a study of CHUNK."""
    case = with_uncertain({"friction.mu": {"dist": "uniform", "low": 0.2, "high": 0.4}})
    draws, _, _ = sample_cases(case, CHUNK + 7, seed=5)
    children = np.random.SeedSequence(5).spawn(3)
    for number, part in enumerate((draws[:CHUNK, 0], draws[CHUNK:, 0])):
        expected = 0.2 + 0.2 * np.random.default_rng(children[number]).random(part.size)
        assert_allclose(part, expected, rtol=1e-15)
    assert np.array_equal(sample_cases(case, CHUNK, seed=5)[0][:, 0], draws[:CHUNK, 0])


def test_a_latin_hypercube_over_several_chunks_has_one_draw_in_each_stratum():
    samples = 2 * CHUNK + 100
    draws, _, _ = sample_cases(with_uncertain({"friction.mu": {"dist": "uniform", "low": 0.0, "high": 1.0}}),
                               samples, seed=8, lhs=True)  # fmt: skip
    assert sorted(np.floor(draws[:, 0] * samples).astype(int)) == list(range(samples))


def test_a_draw_the_case_cannot_take_is_drawn_again():
    """µ ~ normal(0.05, 0.1): a third of the draws are negative. Drawn again, the samples
    follow the normal restricted to µ >= 0, whose mean is m + s φ(a) / (1 − Φ(a)), a = −m/s."""
    samples, mean, sd = 4000, 0.05, 0.1
    draws, cases, redrawn = sample_cases(
        with_uncertain({"friction.mu": {"dist": "normal", "mean": mean, "sd": sd}}), samples, seed=3
    )
    assert np.all(draws >= 0.0)
    assert [case.problem.friction.mu for case in cases] == list(draws[:, 0])
    a = -mean / sd
    truncated = stats.truncnorm(a, np.inf, loc=mean, scale=sd)
    assert abs(redrawn - samples * stats.norm.cdf(a) / (1 - stats.norm.cdf(a))) < 5 * math.sqrt(samples)
    assert abs(draws.mean() - truncated.mean()) < 4 * truncated.std() / math.sqrt(samples)


def test_distributions_the_case_mostly_cannot_take_are_refused():
    case = with_uncertain({"friction.mu": {"dist": "triangular", "low": -10, "mode": 0.1, "high": 0.2}})
    with pytest.raises(StudyError, match=r"draws were values the case cannot take \(the last: friction.mu: "):
        sample_cases(case, 100, seed=0)


@pytest.mark.parametrize("path", sorted(CASES.glob("*.yaml")), ids=lambda path: path.stem)
def test_every_bundled_track_and_law_samples(path):
    case = runout.read_cases(str(path))[0]
    block = {"friction.mu": {"dist": "uniform", "low": 0.05, "high": 0.6}}
    if case.problem.friction.law == "voellmy":
        block["friction.xi"] = {"dist": "lognormal", "median": 500.0, "sigma_log": 0.5}
    sampled = runout.case_from_dict({**case.mapping, "uncertain": block}, source=case.source)
    study = monte_carlo(sampled, 20 if case.model == "block" else 4, seed=3)
    assert study.statistics()["L_front" if case.model == "flow" else "L"]["count"] == study.samples
    assert_allclose([result.case.problem.friction.mu for result in study.results], study.draws[:, 0], rtol=0)


def test_a_case_without_the_block_has_nothing_to_sample():
    with pytest.raises(StudyError, match="the case has no uncertain block to sample"):
        monte_carlo(runout.case_from_dict(SPIRAL), 10)


# --- statistics of the run-out ---------------------------------------------------------------


def run_out_at(mu):
    return runout.simulate(runout.case_from_dict({**SPIRAL, "friction": {"mu": mu}})).L


def test_quantiles_of_the_run_out_are_the_run_out_at_the_quantiles_of_mu():
    """L falls as µ grows, so the q quantile of L is L at the 1 − q quantile of µ. The sample
    p quantile of µ ~ normal(m, s) has, from the asymptotic normality of order statistics,
    sd s √(p(1 − p)/n) / φ(z_p); L maps that to |dL/dµ| times it. Allowed: 4 of those sds
    (the spacing of the order statistics, s / (n φ), is 30 times smaller)."""
    n, mean, sd = 2000, 0.3, 0.03
    study = monte_carlo(with_uncertain({"friction.mu": {"dist": "normal", "mean": mean, "sd": sd}}), n, seed=7)
    reported = study.statistics()["L"]
    for name, level in QUANTILES.items():
        z = NormalDist().inv_cdf(1.0 - level)
        mu = mean + sd * z
        slope = (run_out_at(mu + 1e-4) - run_out_at(mu - 1e-4)) / 2e-4
        spread = sd * math.sqrt(level * (1.0 - level) / n) / NormalDist().pdf(z)
        assert abs(reported[name] - run_out_at(mu)) < 4.0 * abs(slope) * spread, name


def test_latin_hypercube_quantiles_of_the_run_out_are_within_one_stratum():
    """With one draw of µ in each of the n strata [i/n, (i+1)/n) of its CDF, the i-th smallest µ
    lies in stratum i; the linear quantile at level q between the order statistics at (n − 1)q
    is then bracketed by L at the µ quantiles of the strata's ends, exactly."""
    n, mean, sd = 500, 0.3, 0.03
    case = with_uncertain({"friction.mu": {"dist": "normal", "mean": mean, "sd": sd}})
    reported = monte_carlo(case, n, seed=7, lhs=True).statistics()["L"]
    mu = stats.norm(mean, sd).ppf
    for name, level in QUANTILES.items():
        position = (n - 1) * level
        low, high = math.floor(position), math.ceil(position)  # the order statistics of L used
        shortest, longest = run_out_at(mu((n - low) / n)), run_out_at(mu((n - 1 - high) / n))  # L_(i) = L(µ_(n−1−i))
        assert shortest * (1 - 1e-7) <= reported[name] <= longest * (1 + 1e-7), name


def test_statistics_skip_the_values_that_do_not_exist():
    """A block that stops on the slope has no v_foot; an unbounded run-out (µ = 0 is drawn) makes
    the mean of L infinite and its sd not exist."""
    case = with_uncertain({"friction.mu": {"dist": "triangular", "low": 0.0, "mode": 0.0, "high": 0.9}})
    study = monte_carlo(case, 300, seed=1)
    statistics = study.statistics()
    stopped_on_slope = int(np.count_nonzero(~study.outcomes["reached_foot"]))
    assert 0 < stopped_on_slope < 300
    assert statistics["v_foot"]["count"] == 300 - stopped_on_slope
    assert statistics["L"]["count"] == 300
    unbounded = int(np.count_nonzero(study.outcomes["unbounded"]))
    if unbounded:
        assert statistics["L"]["mean"] == math.inf and statistics["L"]["sd"] is None
    else:
        assert math.isfinite(statistics["L"]["mean"]) and statistics["L"]["sd"] > 0


def test_quantiles_between_finite_and_infinite_values():
    ordered = np.array([1.0, 2.0, math.inf, math.inf])
    assert quantile(ordered, 0.0) == 1.0
    assert quantile(ordered, 0.5) == math.inf  # between 2 and ∞
    assert quantile(ordered, 1.0) == math.inf  # between ∞ and ∞: no nan
    assert quantile(np.array([1.0, 2.0, 3.0]), 0.25) == 1.5


# --- P(stop beyond x) ------------------------------------------------------------------------

PLANE = {"name": "plane", "track": {"plane": {"slope_deg": 35.0, "height": 100.0}}, "friction": {"mu": 0.4}}


def test_the_wilson_interval_covers_the_true_probability():
    """On a plane H/L = µ exactly, so the block stops at x = h/µ − h/tan β and, with µ uniform
    on [0.2, 0.6], P(stop beyond x) = P(µ < h / (x + h/tan β)) = (µ* − 0.2) / 0.4."""
    height, incline = 100.0, math.tan(math.radians(35.0))
    case = runout.case_from_dict({**PLANE, "uncertain": {"friction.mu": {"dist": "uniform", "low": 0.2, "high": 0.6}}})
    truth = {height / mu - height / incline: (mu - 0.2) / 0.4 for mu in (0.24, 0.4, 0.56)}
    study = monte_carlo(case, 400, seed=12)
    for x, probability in truth.items():
        estimate, (low, high) = study.exceedance(x)
        assert estimate == np.mean(height / study.draws[:, 0] - height / incline > x)
        assert low <= probability <= high, (x, probability, low, high)


def test_the_wilson_interval_is_the_score_test_inverted_and_covers_95_percent():
    """Its ends p solve (k − n p)² = z² n p (1 − p); over the binomial's outcomes it covers p
    with probability near 0.95 (the exact sum)."""
    z, n = NormalDist().inv_cdf(0.975), 400
    for successes in (0, 3, 200, 399):
        for end in wilson_interval(successes, n):
            assert_allclose((successes - n * end) ** 2, z * z * n * end * (1 - end), atol=1e-9)
    for probability in (0.02, 0.1, 0.5, 0.9):
        covered = [k for k in range(n + 1) if wilson_interval(k, n)[0] <= probability <= wilson_interval(k, n)[1]]
        assert 0.94 <= stats.binom.pmf(covered, n, probability).sum() <= 0.96


# --- the command line ------------------------------------------------------------------------


def write_case(folder, document):
    path = folder / "case.yaml"
    path.write_text(yaml.safe_dump(document, allow_unicode=True))
    return str(path)


def probabilistic(*args):
    return CliRunner().invoke(main, ["probabilistic", *args])


@pytest.fixture
def uncertain_plane(tmp_path):
    return write_case(tmp_path, {**PLANE, "uncertain": {"friction.mu": {"dist": "uniform", "low": 0.2, "high": 0.6}}})


def test_command_json_is_the_contract(uncertain_plane):
    result = probabilistic(uncertain_plane, "--samples", "200", "--seed", "4", "--beyond", "0", "--beyond", "100",
                           "--format", "json")  # fmt: skip
    assert result.exit_code == 0, result.output
    (record,) = json.loads(result.stdout)
    assert {"name", "samples", "seed", "released_fraction", "stats", "beyond"} <= set(record)
    assert (record["name"], record["samples"], record["seed"], record["released_fraction"]) == ("plane", 200, 4, 1.0)
    assert list(record["stats"]) == ["L", "past_foot", "stop_x", "v_foot", "H_over_L", "v_max", "reach_x"]
    for stats_of in record["stats"].values():
        assert list(stats_of) == ["mean", "sd", "p05", "p10", "p50", "p90", "p95", "count"]
    assert [item["x"] for item in record["beyond"]] == [0.0, 100.0]
    assert record["beyond"][0]["probability"] == 1.0  # every block runs onto the flat
    low, high = record["beyond"][1]["ci95"]
    assert low <= record["beyond"][1]["probability"] <= high
    assert record["beyond"][1]["reach_probability"] == record["beyond"][1]["probability"]  # on a plane: no way back
    assert record["beyond"][1]["reach_ci95"] == record["beyond"][1]["ci95"]
    assert record["stats"]["reach_x"] == record["stats"]["stop_x"]
    assert_allclose(record["stats"]["H_over_L"]["p50"], 0.4, atol=0.05)  # Heim: H/L = µ on a plane


def test_command_writes_every_sample_and_its_result(uncertain_plane, tmp_path):
    path = tmp_path / "samples.csv"
    result = probabilistic(uncertain_plane, "--samples", "50", "--samples-csv", str(path), "--format", "json")
    assert result.exit_code == 0
    assert result.stderr == f"wrote {path}\n"
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == 50
    assert list(rows[0])[:3] == ["sample", "friction.mu", "motion"]
    (record,) = json.loads(result.stdout)
    mu = np.array([float(row["friction.mu"]) for row in rows])
    assert_allclose(np.median([float(row["L"]) for row in rows]), record["stats"]["L"]["p50"], rtol=1e-15)
    assert_allclose([float(row["L"]) for row in rows], 100.0 / mu, rtol=1e-8)  # H/L = µ, H = 100 m


def test_same_seed_same_output_and_lhs_differs(uncertain_plane):
    first = probabilistic(uncertain_plane, "--samples", "30", "--seed", "9", "--format", "jsonl").stdout
    assert probabilistic(uncertain_plane, "--samples", "30", "--seed", "9", "--format", "jsonl").stdout == first
    assert (
        probabilistic(uncertain_plane, "--samples", "30", "--seed", "9", "--lhs", "--format", "jsonl").stdout != first
    )


def test_command_reports_a_case_without_the_block_and_goes_on(uncertain_plane):
    plain = str(CASES / "planar-incline.yaml")
    result = CliRunner().invoke(main, ["probabilistic", plain, "--samples", "10", "--format", "jsonl"])
    assert result.exit_code == 1
    assert result.stderr == (
        f"error: {plain}: document 1: the case has no uncertain block to sample (dotted case keys and their"
        " distributions)\n"
    )


def test_command_plots_the_exceedance_over_the_profile(uncertain_plane, tmp_path, monkeypatch):
    from matplotlib.image import imread

    from runout import plots

    figures, draw = [], plots.exceedance_figure

    def keep(*args):
        figures.append(draw(*args))
        return figures[-1]

    monkeypatch.setattr(plots, "exceedance_figure", keep)
    path = tmp_path / "exceedance.png"
    result = probabilistic(uncertain_plane, "--samples", "100", "--beyond", "150", "--plot", str(path), "--format",
                           "json")  # fmt: skip
    assert result.exit_code == 0
    height, width, _ = imread(path).shape
    assert width > 800 and height > 600
    (figure,) = figures
    curve = figure.axes[0].lines[0].get_xydata()
    study = monte_carlo(runout.read_cases(uncertain_plane)[0], 100, seed=0)
    for x, probability in curve[::50]:
        assert probability == study.exceedance(x)[0]
    assert [axes.get_title() for axes in figure.axes][1].startswith("Slope profile, vertical exaggeration ")


def test_commands_import_neither_scipy_nor_matplotlib_without_a_plot(uncertain_plane):
    heavy = ["scipy", "matplotlib"]
    assert modules_imported_by(["probabilistic", uncertain_plane, "--samples", "5"], heavy) == []
    arguments = ["back-analyse", str(CASES / "planar-incline.yaml"), "--runout", "300"]
    assert modules_imported_by(arguments, heavy) == []


def test_samples_of_several_cases_are_numbered_from_one_as_the_help_says(tmp_path):
    block = {"friction.mu": {"dist": "uniform", "low": 0.2, "high": 0.6}}
    cases = tmp_path / "two.yaml"
    cases.write_text(
        yaml.safe_dump({**PLANE, "uncertain": block}) + "---\n" + yaml.safe_dump({**PLANE, "uncertain": block})
    )
    result = probabilistic(str(cases), "--samples", "5", "--samples-csv", str(tmp_path / "s.csv"), "--format", "jsonl")
    assert result.exit_code == 0
    assert sorted(path.name for path in tmp_path.glob("s*.csv")) == ["s-1.csv", "s-2.csv"]


def test_a_samples_file_that_cannot_be_written_is_one_error_line(uncertain_plane, tmp_path, monkeypatch):
    def full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("runout.cli.probabilistic.open", full, raising=False)
    path = tmp_path / "s.csv"
    result = probabilistic(uncertain_plane, "--samples", "5", "--samples-csv", str(path), "--format", "jsonl")
    assert result.exit_code == 1
    assert len(result.stdout.splitlines()) == 1  # the study is still printed
    assert result.stderr == f"error: cannot write {path}: No space left on device\n"
