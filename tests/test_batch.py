"""Batch runs and bad input: no result lost, no traceback, finite numbers (issue 5)."""

import json
import math
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from runout.cases import CaseError, build_case
from runout.cli import main
from runout.physics.exact import simulate_exact
from runout.physics.runout import simulate_curvature
from runout.results import Result

CASES = Path(__file__).resolve().parent.parent / "cases"
PLANE = "track: {plane: {slope_deg: 35, height: 100}}\nfriction: {mu: 0.4}\n"


def invoke(*args, input=None):
    return CliRunner().invoke(main, list(args), input=input)


def numbers(record):
    for key, value in record.items():
        if isinstance(value, dict):
            yield from numbers(value)
        elif isinstance(value, float):
            yield key, value


def test_validate_reports_per_file_and_exit_status(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(PLANE + "---\nfriction: {mu: 1}\n")
    result = invoke("validate", str(CASES / "planar-incline.yaml"), str(bad))
    assert result.exit_code == 1
    assert result.stdout.splitlines() == [
        f"{CASES / 'planar-incline.yaml'}: 1 valid, 0 invalid",
        f"{bad}: 1 valid, 1 invalid",
    ]
    assert "document 2: track: is required" in result.stderr
    assert invoke("validate", str(CASES / "*.yaml")).exit_code == 0


def test_a_case_that_breaks_the_program_costs_only_its_own_result(tmp_path, monkeypatch):
    """A bug met by one case of a batch: that case alone fails, the batch is not rerun."""
    from runout.physics import friction, runout

    real_runout, real_integrate = friction.Coulomb.flat_runout, runout.integrate
    integrations = []

    def fragile(self, speed, gravity):
        if self.mu == 0.123:
            raise ZeroDivisionError("planted")
        return real_runout(self, speed, gravity)

    def counted(*args, **kwargs):
        integrations.append(args[2].size)
        return real_integrate(*args, **kwargs)

    monkeypatch.setattr(friction.Coulomb, "flat_runout", fragile)
    monkeypatch.setattr(runout, "integrate", counted)
    path = tmp_path / "three.yaml"
    path.write_text(PLANE + "---\n" + PLANE.replace("0.4", "0.123") + "---\n" + PLANE.replace("0.4", "0.5"))
    result = invoke("simulate", str(path), "--format", "jsonl")
    assert result.exit_code == 1
    assert [json.loads(line)["mu"] for line in result.stdout.splitlines()] == [0.4, 0.5]
    assert "document 2: internal error (ZeroDivisionError: planted); rerun with --debug" in result.stderr
    assert "Traceback" not in result.stderr
    assert integrations == [3]  # one lockstep integration of the three lanes, no rerun
    debugged = invoke("--debug", "simulate", str(path), "--format", "jsonl")
    assert isinstance(debugged.exception.__cause__, ZeroDivisionError)


def test_a_case_whose_setup_breaks_fails_alone(monkeypatch):
    """A track whose scales are not numbers is refused for itself; its batch still runs."""
    import dataclasses

    import runout

    good = runout.case_from_dict({"track": {"plane": {"slope_deg": 35, "height": 100}}, "friction": {"mu": 0.4}})

    class Broken:
        length, length_scale, release_slope = 100.0, float("nan"), 0.6

    bad = dataclasses.replace(good, problem=dataclasses.replace(good.problem, track=Broken()))
    results = runout.simulate([good, bad, good], errors="return")
    assert [type(item).__name__ for item in results] == ["Result", "SimulationError", "Result"]
    assert "length scale is nan" in str(results[1])
    assert not results[1].internal


def test_nothing_but_data_on_stdout_and_no_progress_off_a_terminal(tmp_path):
    result = invoke("sweep-mu", str(CASES / "example2-frictional-spiral.yaml"), "--steps", "5", "--format", "jsonl")
    assert result.exit_code == 0
    assert result.stderr == ""
    assert all(json.loads(line) for line in result.stdout.splitlines())


EXTREMES = [
    "track: {circle: {radius: 1.0e-3}}\nrelease: {slope_deg: 60}\nfriction: {mu: 0.2}\n",
    "track: {circle: {radius: 1.0e+6}}\nrelease: {slope_deg: 60}\nfriction: {mu: 0.2}\n",
    "track: {plane: {slope_deg: 45, height: 1.0e-3}}\nfriction: {mu: 0.2}\n",
    "track: {plane: {slope_deg: 45, height: 1.0e+6}}\nfriction: {mu: 0.2}\n",
    "track: {spiral: {a: 200, k: 0.3}}\nrelease: {slope_deg: 89.999}\nfriction: {mu: 1000}\n",
    "track: {spiral: {a: 200, k: 0.3}}\nrelease: {slope_deg: 89.999, v0: 10}\nfriction: {mu: 1000}\n",
    "track: {spiral: {a: 200, k: 0.3}}\nrelease: {slope_deg: 90, v0: 10}\nfriction: {mu: 0.3}\n",
    "track: {spiral: {a: 1.0e-130, k: 50}}\nrelease: {slope_deg: 30}\nfriction: {mu: 0.05}\n",
    "track: {spiral: {a: 1.0e+40, k: -50}}\nrelease: {slope_deg: 10}\nfriction: {mu: 0.05}\n",
    "track: {spiral: {a: 1.0e+120, k: -50}}\nrelease: {slope_deg: 60}\nfriction: {mu: 0.2}\n",
    "track: {survey: {p1: {x: 0, z: 1.0e-3, slope_deg: 89.999}, p2: {x: 1.0e-3, z: 0, slope_deg: 0}}}\n"
    "friction: {mu: 0.1}\n",
]  # fmt: skip


@pytest.mark.parametrize("method", ["curvature", "exact"])
@pytest.mark.parametrize("text", EXTREMES)
def test_extreme_but_finite_input_gives_numbers_or_a_clean_error(tmp_path, text, method):
    path = tmp_path / "extreme.yaml"
    path.write_text(text)
    result = invoke("simulate", str(path), "--format", "jsonl", "--method", method)
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr
    if result.exit_code == 1:
        assert result.stderr.startswith("error: ") and result.stdout == ""
        return
    assert result.exit_code == 0
    record = json.loads(result.stdout)
    for key, value in numbers(record):
        assert math.isfinite(value), key


# --- fuzzing ------------------------------------------------------------------------------

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=8), st.sampled_from(["1e6", ".nan", "-.inf", "45"]),
)  # fmt: skip
keys = st.sampled_from(
    ["name", "g", "track", "release", "friction", "sphere_radius", "spiral", "circle", "polar", "survey", "plane",
     "a", "k", "alpha_deg", "radius", "p1", "p2", "R", "theta_deg", "x", "z", "slope_deg", "height", "v0", "mu",
     "phi_deg", "trak", "mu ", ""]
)  # fmt: skip
documents = st.recursive(
    scalars, lambda inner: st.dictionaries(keys, inner, max_size=5) | st.lists(inner, max_size=3), max_leaves=12
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(document=documents)
def test_random_documents_never_raise_anything_but_a_case_error(document):
    try:
        case = build_case(document, "fuzz.yaml", 1, "fuzz")
    except CaseError as error:
        assert str(error).startswith("fuzz.yaml: document 1")
        return
    for result in (simulate_curvature(case.problem)[0], simulate_exact(case.problem)):
        assert Result.of_run(case, result).to_dict()["name"] == case.name


@settings(max_examples=40, deadline=None)
@given(document=documents)
def test_random_documents_through_the_command_line(document):
    text = yaml.safe_dump(document)
    result = CliRunner().invoke(main, ["simulate", "-", "--format", "jsonl"], input=text)
    assert result.exit_code in (0, 1), result.output
    assert result.exception is None or isinstance(result.exception, SystemExit)
    assert "Traceback" not in result.stderr


valid_tracks = st.one_of(
    st.builds(lambda a, k: {"spiral": {"a": a, "k": k}}, st.floats(1.0, 1e4), st.floats(-1.0, 2.0)),
    st.builds(lambda r: {"circle": {"radius": r}}, st.floats(1e-3, 1e6)),
    st.builds(lambda b, h: {"plane": {"slope_deg": b, "height": h}}, st.floats(1.0, 90.0), st.floats(1e-3, 1e6)),
)
valid_cases = st.builds(
    lambda track, release, v0, mu: {
        "track": track,
        **({} if "plane" in track else {"release": {"slope_deg": release, "v0": v0}}),
        "friction": {"mu": mu},
    },
    valid_tracks, st.floats(1.0, 90.0), st.floats(0.0, 50.0), st.floats(0.0, 2.0),
)  # fmt: skip


@settings(max_examples=80, deadline=None)
@given(document=valid_cases)
def test_random_valid_cases_give_finite_ordered_results(document):
    try:
        case = build_case(document, "fuzz.yaml", 1, "fuzz")
    except CaseError:
        return  # a spiral whose size is out of range is refused, with its reason
    result, _ = simulate_curvature(case.problem)
    record = Result.of_run(case, result).to_dict()
    for key, value in numbers(record):
        assert math.isfinite(value), key
    if not result.released:
        return
    assert result.v_max >= (result.v_foot or 0.0) >= 0.0
    assert result.H >= 0.0
    if not result.unbounded:
        assert result.L >= 0.0  # 0 for a speck of release speed where friction holds
        assert result.H_over_L is None or result.H_over_L >= 0.0
        assert result.t_stop >= (result.t_foot or 0.0)
