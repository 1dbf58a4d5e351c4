"""Benchmarks (`make bench`): one case, a µ sweep, a 10,000-case batch and startup, with alternatives.

Prints medians over repeated runs and ratios; the machines are shared and noisy, so no
threshold is asserted here.
"""

from __future__ import annotations

import dataclasses
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import numpy as np  # noqa: E402
from conftest import spiral_slope  # noqa: E402

import runout  # noqa: E402
from runout.api import with_friction_coefficient  # noqa: E402
from runout.physics.exact import simulate_exact  # noqa: E402
from runout.physics.exact_lanes import solve_exact  # noqa: E402
from runout.physics.friction import Coulomb  # noqa: E402
from runout.physics.runout import Problem, simulate_curvature  # noqa: E402
from runout.physics.tracks import SpiralTrack  # noqa: E402

CASES = Path(__file__).resolve().parent.parent / "cases"
PEAK_COLUMNS = ("v_max", "peak_amplification", "peak_N_over_W")
SPIRALS = {
    "Example 2 (k=0.3, 45°, µ=0.3)": (200.0, 0.3, 45.0, 0.3),
    "Example 1 (circle, 90°, µ=0)": (100.0, 0.0, 90.0, 0.0),
    "stop on curve (k=0.3, 60°, µ=0.6)": (100.0, 0.3, 60.0, 0.6),
    "steep k=-1 (80°, µ=0.5)": (200.0, -1.0, 80.0, 0.5),
    "flat k=2 (10°, µ=0.05)": (200.0, 2.0, 10.0, 0.05),
}


def median_seconds(function, repeats=15):
    function()  # warm up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def scipy_along_track(slope):
    """The same problem by scipy's DOP853 (rtol 1e-8) with foot and stop events.

    The right-hand side is plain-float ``math`` (the along-track form on the spiral in
    arc length), the fastest way to feed scipy one case at a time; a Voellmy law adds
    its drag ``g v² / (ξ h)``.
    """
    from scipy.integrate import solve_ivp

    release_slope, radius, k = slope.track.release_slope, slope.track.release_radius_of_curvature, slope.track.spiral.k
    g, mu, length = slope.gravity, slope.friction.mu, slope.track.length
    drag = g / slope.friction.drag_length if hasattr(slope.friction, "drag_length") else 0.0

    def rhs(t, state):
        s, v = state
        beta = release_slope - (math.log1p(k * s / radius) / k if k else s / radius)
        return [v, g * math.sin(beta) - mu * (g * math.cos(beta) + v * v / (radius + k * s)) - drag * v * v]

    def foot(t, state):
        return state[0] - length

    def stop(t, state):
        return state[1]

    foot.terminal = stop.terminal = True
    stop.direction = -1
    return solve_ivp(rhs, (0.0, 1e9), [0.0, slope.release_speed], method="DOP853", rtol=1e-8, atol=1e-10,
                     events=(foot, stop))  # fmt: skip


def main():
    print("Single case, default settings (median of 15 runs)")
    print(f"{'case':36s} {'curvature ms':>13s} {'exact ms':>9s} {'lockstep':>9s}", end="")
    print(f" {'scipy ms':>9s} {'curv/scipy':>10s}  steps")
    ratios = []
    for label, parameters in SPIRALS.items():
        slope = spiral_slope(*parameters)
        curvature = median_seconds(lambda s=slope: simulate_curvature(s))
        exact = median_seconds(lambda s=slope: simulate_exact(s))
        lockstep = median_seconds(lambda s=slope: solve_exact([s]))
        scipy = median_seconds(lambda s=slope: scipy_along_track(s))
        steps = int(simulate_curvature(slope)[1].steps[0])
        ratios.append(curvature / scipy)
        times = f"{curvature * 1e3:13.1f} {exact * 1e3:9.2f} {lockstep * 1e3:9.2f} {scipy * 1e3:9.1f}"
        print(f"{label:36s} {times} {curvature / scipy:10.2f}  {steps}")
    print(f"median curvature/scipy ratio: {statistics.median(ratios):.2f}")

    print("\nAccuracy at default settings against the exact first integral")
    worst = 0.0
    for k in (-1.0, 0.0, 0.5, 1.0, 2.0):
        for release in (10.0, 30.0, 60.0, 90.0):
            for mu in (0.0, 0.1, 0.3, 0.6, 1.0):
                slope = spiral_slope(200.0, k, release, mu)
                if not slope.released:
                    continue
                result, exact = simulate_curvature(slope)[0], simulate_exact(slope)
                for name in ("v_foot", "t_foot", "t_stop", "L", "H_over_L", "peak_amplification", "v_max"):
                    value, reference = getattr(result, name), getattr(exact, name)
                    if reference and np.isfinite(reference):
                        worst = max(worst, abs(value - reference) / abs(reference))
    print(f"worst relative difference over k ∈ [-1, 2], β0 ∈ [10°, 90°], µ ∈ [0, 1]: {worst:.1e}")
    sweep_benchmark()
    xi_sweep_benchmark()
    profile_benchmark()
    survey_benchmark()
    dem_benchmark()
    probabilistic_benchmark()
    back_analysis_benchmark()
    exact_sweep_benchmark()
    exact_lanes_benchmark()
    exact_profile_probabilistic_benchmark()
    exact_profile_sweep_benchmark()
    batch_benchmark()
    workers_benchmark()
    workers_benchmark(samples=20_000, rounds=1)  # the runs, not the workers' start, dominate


def lockstep_against_scipy(lockstep_run, problems, rounds=3):
    """Medians of a lockstep run (each of 5 repeats) and of a loop of ``scipy_along_track`` over
    ``problems``, interleaved so that both see the same machine."""
    lockstep, loop = [], []
    for _ in range(rounds):
        lockstep.append(median_seconds(lockstep_run, repeats=5))
        start = time.perf_counter()
        for problem in problems:
            scipy_along_track(problem)
        loop.append(time.perf_counter() - start)
    return statistics.median(lockstep), statistics.median(loop)


def sweep_benchmark(values=1000):
    """issue 3: a 1000-value µ sweep in lockstep (through the API) against a loop of solve_ivp(DOP853, rtol=1e-8)."""
    case = runout.read_cases(str(CASES / "example2-frictional-spiral.yaml"))[0]
    mus = np.linspace(0.01, 0.95, values)
    print(f"\nSweep of {values} values of µ on Example 2 (k = 0.3, β0 = 45°), default settings")
    problems = [result.case.problem for result in runout.sweep_mu(case, mus)]
    lockstep, loop = lockstep_against_scipy(lambda: runout.sweep_mu(case, mus), problems)
    print(f"runout.sweep_mu, lockstep method of curvature: {lockstep * 1e3:8.1f} ms (median of 3 × 5)")
    print(f"loop of scipy DOP853 rtol=1e-8 with foot and stop events: {loop * 1e3:8.1f} ms (median of 3)")
    print(f"speed-up: {loop / lockstep:.1f}x (target: at least 20x)")
    results = runout.sweep_mu(case, mus)
    worst = max(abs(r.H_over_L - e.H_over_L) / e.H_over_L for r, e in zip(results, map(simulate_exact, problems)))
    print(f"worst relative difference of H/L from the exact first integral: {worst:.1e}")


def xi_sweep_benchmark(values=1000):
    """issue 11: a 1000-value ξ sweep of a Voellmy case in lockstep against a loop of solve_ivp."""
    case = runout.read_cases(str(CASES / "voellmy-rock-avalanche.yaml"))[0]
    xis = np.geomspace(100.0, 10000.0, values)
    print(f"\nSweep of {values} values of ξ (100 … 10,000 m/s², µ = 0.1, h = 5 m) on the Example 2 spiral")
    problems = [result.case.problem for result in runout.sweep(case, "friction.xi", xis)]
    lockstep, loop = lockstep_against_scipy(lambda: runout.sweep(case, "friction.xi", xis), problems)
    print(f"runout.sweep over friction.xi, lockstep: {lockstep * 1e3:8.1f} ms (median of 3 × 5)")
    print(f"loop of scipy DOP853 rtol=1e-8 with foot and stop events: {loop * 1e3:8.1f} ms (median of 3)")
    print(f"speed-up: {loop / lockstep:.1f}x (target: at least 10x)")


def scipy_on_profile(problem):
    """The same profile run by scipy's DOP853 (rtol 1e-8) on the same fitted line: the
    along-ground equation, one leg per direction (friction against that leg's direction,
    so that the speed crosses 0 smoothly at the stop event), at rest where |tan β| ≤ µ.
    No lift-off (the benchmark's case has none)."""
    from scipy.integrate import solve_ivp

    ground, mu, g = problem.track.ground, problem.friction.mu, problem.gravity

    def leg(direction):
        def rhs(t, state):
            slope, curvature = (float(value) for value in ground.geometry(state[0]))
            return [state[1], g * math.sin(slope) - direction * mu * (g * math.cos(slope) + state[1] ** 2 * curvature)]

        return rhs

    def stop(t, state):
        return state[1]

    stop.terminal = True
    s, v = problem.track.release, problem.release_speed
    for _ in range(100):
        slope = float(ground.slope(s))
        if v == 0.0 and abs(math.tan(slope)) <= mu:
            break
        direction = math.copysign(1.0, v or slope)
        v = v or direction * 1e-9
        solution = solve_ivp(leg(direction), (0.0, 1e5), [s, v], method="DOP853", rtol=1e-8, atol=1e-10, events=stop)
        s, v = solution.y[0, -1], 0.0
    return s


def profile_benchmark(values=1000):
    """issue 9: one profile case, and a 1000-µ sweep on a profile against a scipy loop on the same spline."""
    case = runout.read_cases(str(CASES / "profile-counter-slope.yaml"))[0]
    crest = runout.read_cases(str(CASES / "profile-crest-launch.yaml"))[0]
    print("\nProfile tracks (cases/profile-*.yaml), default settings, the fitted line built once")
    for item in (case, crest):
        seconds = median_seconds(lambda item=item: runout.simulate(item), repeats=9)
        result = runout.simulate(item)
        print(f"{item.name}: {seconds * 1e3:6.1f} ms a run (median of 9; {result.reversals} reversals,"
              f" {len(result.flights)} flights; target: under 100 ms)")  # fmt: skip
    mus = np.linspace(0.2, 0.6, values)
    problems = [result.case.problem for result in runout.sweep_mu(case, mus)]
    lockstep = median_seconds(lambda: runout.sweep_mu(case, mus), repeats=3)
    sample = problems[:: values // 50]  # scipy at 50 of the values, scaled to all of them
    start = time.perf_counter()
    stops = [scipy_on_profile(problem) for problem in sample]
    loop = (time.perf_counter() - start) * values / len(sample)
    results = runout.sweep_mu(case, mus)[:: values // 50]
    ground = case.problem.track.ground
    worst = max(abs(float(ground.position(s)[0]) - r.stop[0]) for s, r in zip(stops, results))
    print(f"runout.sweep_mu over {values} values of µ (0.2 … 0.6): {lockstep * 1e3:8.1f} ms (median of 3)")
    print(f"loop of scipy DOP853 rtol=1e-8 on the same line, both ways: {loop * 1e3:8.1f} ms (50 runs, scaled)")
    print(f"speed-up: {loop / lockstep:.1f}x (target: at least 10x); worst stop difference {worst:.2g} m")


def survey_benchmark(values=1000):
    """issue 19: the sparse surveys of tests/sparse_surveys.py read as planes, one run each against
    the independent closed-form oracle (tests/planes_oracle.py), and a 1000-µ sweep on one of them."""
    from planes_oracle import run_survey
    from sparse_surveys import SURVEYS, as_case

    print("\nSparse surveys read as planes (tests/sparse_surveys.py), one run, median of 9")
    print(f"{'survey':36s} {'runout ms':>10s} {'oracle ms':>10s} {'corners':>8s} {'|Δstop| m':>10s}")
    for survey in SURVEYS:
        case = runout.case_from_dict(as_case(survey))
        seconds = median_seconds(lambda case=case: runout.simulate(case), repeats=9)
        oracle = median_seconds(lambda survey=survey: run_survey(survey), repeats=9)
        stop = runout.simulate(case).stop[0] - run_survey(survey)["stop"]["x"]
        corners = case.problem.track.ground.corners.size
        print(f"{survey['name'][:36]:36s} {seconds * 1e3:10.1f} {oracle * 1e3:10.1f} {corners:8d} {abs(stop):10.1e}")
    survey = next(survey for survey in SURVEYS if survey["name"] == "valley with a counter-slope")
    case = runout.case_from_dict(as_case(survey))
    mus = np.linspace(0.2, 0.5, values)
    lockstep = median_seconds(lambda: runout.sweep_mu(case, mus), repeats=3)
    sample = mus[:: values // 50]
    start = time.perf_counter()
    for mu in sample:
        run_survey({**survey, "friction": {"mu": float(mu)}})
    loop = (time.perf_counter() - start) * values / sample.size
    print(f"runout.sweep_mu over {values} values of µ on the valley survey: {lockstep * 1e3:8.1f} ms (median of 3)")
    print(f"loop of the oracle (closed forms plane by plane, Python): {loop * 1e3:8.1f} ms (50 runs, scaled)")
    print(f"ratio: {loop / lockstep:.2f}x the oracle loop")


def dem_benchmark():
    """issue 19: the bundled DEM case read (raster sampled by cubic convolution, the reading chosen)
    and run, at the cell size and at a quarter of it."""
    print("\nThe DEM case (cases/dem-gully.yaml, 5 m cells), median of 5")
    for spacing in (None, 1.25):

        def read(spacing=spacing):
            (case,) = runout.read_cases(str(CASES / "dem-gully.yaml"))
            if spacing is None:
                return case
            from runout.cases import with_values

            return with_values(case, {"track.dem.spacing": spacing})

        def build(spacing=spacing):
            runout.cases._ground.cache_clear()
            return read(spacing)

        building = median_seconds(build, repeats=5)
        case = read()
        running = median_seconds(lambda case=case: runout.simulate(case), repeats=5)
        points = case.problem.track.ground.x.size
        label = "cell size" if spacing is None else f"{spacing} m"
        print(f"spacing {label:10s}: read {building * 1e3:7.1f} ms ({points} samples), run {running * 1e3:7.1f} ms")


def probabilistic_benchmark(samples=10_000, scipy_runs=300):
    """issue 12: 10,000 Monte Carlo samples on a spiral case, against a solve_ivp loop estimated from a few hundred."""
    from runout.probabilistic import monte_carlo, sample_cases

    path = CASES / "uncertain-spiral.yaml"
    case = runout.read_cases(str(path))[0]
    print(f"\nProbabilistic run-out, {samples} samples of {path.name} (µ normal, release slope triangular)")
    study = monte_carlo(case, samples, seed=1)
    problems = [result.case.problem for result in study.results[:scipy_runs]]
    drawing = median_seconds(lambda: sample_cases(case, samples, seed=1), repeats=3)
    lockstep, loop = [], []
    for _ in range(3):  # interleaved, so that both see the same machine
        start = time.perf_counter()
        monte_carlo(case, samples, seed=1)
        lockstep.append(time.perf_counter() - start)
        start = time.perf_counter()
        for problem in problems:
            scipy_along_track(problem)
        loop.append((time.perf_counter() - start) * samples / scipy_runs)
    lockstep, loop = statistics.median(lockstep), statistics.median(loop)
    print(f"runout.probabilistic.monte_carlo (draw, validate, lockstep curvature): {lockstep:6.2f} s (median of 3)")
    print(f"  of which drawing and validating the {samples} cases: {drawing:6.2f} s (median of 3)")
    print(
        f"loop of scipy DOP853 rtol=1e-8, {scipy_runs} runs timed and scaled to {samples}: {loop:6.2f} s (median of 3)"
    )
    print(f"speed-up: {loop / lockstep:.1f}x")
    runout_command = str(Path(sys.executable).with_name("runout"))
    arguments = [runout_command, "probabilistic", str(path), "--samples", str(samples), "--format", "json"]
    wall = command_seconds(arguments, repeats=3)
    print(f"runout probabilistic --samples {samples}, wall time: {wall:6.2f} s (median of 3)")


def back_analysis_benchmark(targets=10):
    """issue 12: back-analysis of several mapped stops at once."""
    from runout.backanalysis import Target, back_analyse

    case = runout.read_cases(str(CASES / "example2-frictional-spiral.yaml"))[0]
    wanted = [Target("past_foot", value) for value in np.linspace(-100.0, 400.0, targets)]
    seconds = median_seconds(lambda: back_analyse(case, wanted), repeats=5)
    fits = back_analyse(case, wanted)
    worst = max(abs(fit.residual) / fit.result.L for fit in fits)
    print(f"\nBack-analysis of {targets} mapped stops on Example 2 (µ): {seconds * 1e3:6.1f} ms (median of 5),"
          f" worst residual {worst:.1e} of L")  # fmt: skip


EXACT_QUANTITIES = ("v_foot", "v_max", "t_foot", "t_stop", "s_curve", "s_flat", "peak_amplification",
                    "peak_N_over_W", "H", "L", "H_over_L")  # fmt: skip


def worst_relative_difference(results, problems) -> float:
    """Largest relative difference of any result quantity from the scalar exact oracle."""
    worst = 0.0
    for result, reference in zip(results, map(simulate_exact, problems)):
        for name in EXACT_QUANTITIES:
            value, expected = getattr(result, name), getattr(reference, name)
            if expected is not None and math.isfinite(expected) and expected != 0.0:
                worst = max(worst, abs(value - expected) / abs(expected))
    return worst


def exact_sweep_benchmark(values=1000):
    """issue 14: a 1000-value µ sweep by the exact first integral in lockstep, through the API,
    against a loop of solve_ivp(DOP853, rtol=1e-8) with foot and stop events.

    The sweep is computed as columns, the peaks when first read, the Results when read. Timed
    three ways: reading what the scipy loop gives (the motion to the foot or the stop, its time,
    v_foot) with L and H/L; reading every column, the peaks too; and making every Result.
    """
    case = runout.read_cases(str(CASES / "example2-frictional-spiral.yaml"))[0]
    mus = np.linspace(0.01, 0.95, values)
    print(f"\nExact sweep of {values} values of µ on Example 2 (k = 0.3, β0 = 45°), through runout.sweep_mu")
    problems = [with_friction_coefficient(case, float(mu)).problem for mu in mus]
    motion = ("v_foot", "t_stop", "L", "H_over_L")

    def columns(keys):
        sweep = runout.sweep_mu(case, mus, method="exact")
        return [sweep.column(key) for key in keys]

    ways = {
        "columns v_foot, t_stop, L, H/L": (lambda: columns(motion), 31),
        "every column, the peaks too": (lambda: columns(motion + PEAK_COLUMNS), 31),
        "its 1000 Result objects (list(sweep))": (lambda: list(runout.sweep_mu(case, mus, method="exact")), 7),
    }
    times, loop = {way: [] for way in ways}, []
    for _ in range(5):  # interleaved, so that all see the same machine
        for way, (run, repeats) in ways.items():
            times[way].append(median_seconds(run, repeats))
        start = time.perf_counter()
        for problem in problems:
            scipy_along_track(problem)
        loop.append(time.perf_counter() - start)
    loop = statistics.median(loop)
    print(f"loop of scipy DOP853 rtol=1e-8 with foot and stop events: {loop * 1e3:8.1f} ms (median of 5)")
    for way, measured in times.items():
        median = statistics.median(measured)
        print(f"runout.sweep_mu(method='exact'), {way:38s} {median * 1e3:6.2f} ms: {loop / median:4.0f}x")
    print("target: at least 300x")
    worst = worst_relative_difference(runout.sweep_mu(case, mus, method="exact"), problems)
    print(f"worst relative difference of any result from the scalar exact oracle: {worst:.1e}")


def exact_lanes_benchmark(count=100_000):
    """issue 14: 100,000 lanes (µ and the release slope varied) by the exact first integral, through the API."""
    case = runout.read_cases(str(CASES / "example2-frictional-spiral.yaml"))[0]
    spiral, gravity = case.problem.track.spiral, case.problem.gravity
    rng = np.random.default_rng(14)
    slopes, mus = np.radians(rng.uniform(10.0, 90.0, count)), rng.uniform(0.0, 1.0, count)

    def cases():
        return [
            dataclasses.replace(case, problem=Problem(SpiralTrack(spiral, float(spiral.theta_at_slope(slope))),
                                                      Coulomb(float(mu)), gravity))
            for slope, mu in zip(slopes, mus)
        ]  # fmt: skip

    print(f"\n{count:,} cases on the Example 2 spiral, β0 10°–90° and µ 0–1 at random, runout.simulate(method='exact')")
    times = []
    for _ in range(3):  # fresh cases each time: nothing cached from the run before
        batch = cases()
        start = time.perf_counter()
        results = runout.simulate(batch, method="exact")
        times.append(time.perf_counter() - start)
    released = sum(result.released for result in results)
    print(f"wall time {statistics.median(times):.2f} s (median of 3; {released:,} released), target: at most 3 s")
    sample = slice(None, None, count // 1000)
    worst = worst_relative_difference(results[sample], [c.problem for c in batch[sample]])
    print(
        f"worst relative difference of any result from the scalar exact oracle (every {count // 1000}th): {worst:.1e}"
    )


def uncertain_valley():
    """The bundled counter-slope profile with µ uncertain (normal, 0.3 ± 0.03): the samples below
    about µ = 0.31 run up the counter-slope and slide back (one reversal), the others rest on it."""
    (case,) = runout.read_cases(str(CASES / "profile-counter-slope.yaml"))
    ground = {"profile": {"csv": str(CASES / "profile-counter-slope.csv")}}
    spread = {"friction.mu": {"dist": "normal", "mean": 0.3, "sd": 0.03}}
    return runout.case_from_dict({**case.mapping, "track": ground, "uncertain": spread})


def uncertain_valley_survey():
    """The sparse survey "valley with a counter-slope" of tests/sparse_surveys.py (read as planes) with µ
    uncertain (normal, 0.3 ± 0.03): each sample climbs the 28° counter-slope and slides back."""
    from sparse_surveys import BY_NAME, as_case

    document = as_case(BY_NAME["valley with a counter-slope"])
    spread = {"friction.mu": {"dist": "normal", "mean": 0.3, "sd": 0.03}}
    return runout.case_from_dict({**document, "uncertain": spread})


def exact_profile_probabilistic_benchmark(samples=10_000, rounds=3):
    """issue 23: 10,000 Monte Carlo samples on a valley profile, --method exact against --method curvature:
    the bundled counter-slope profile (read as a spline) and a sparse survey of a valley (planes)."""
    for label, case in (("profile-counter-slope, a spline", uncertain_valley()),
                        ("the sparse valley survey, planes", uncertain_valley_survey())):  # fmt: skip
        _exact_profile_probabilistic(label, case, samples, rounds)


def _exact_profile_probabilistic(label, case, samples, rounds):
    from runout.probabilistic import monte_carlo, sample_cases

    print(f"\nProbabilistic run-out on a valley profile ({label}, µ normal 0.3 ± 0.03), {samples} samples")
    times = {"exact": [], "curvature": []}
    studies = {}
    for _ in range(rounds):  # interleaved, so that both see the same machine
        for method in times:
            start = time.perf_counter()
            studies[method] = monte_carlo(case, samples, seed=1, method=method)
            times[method].append(time.perf_counter() - start)
    drawing = median_seconds(lambda: sample_cases(case, samples, seed=1), repeats=3)
    exact, curvature = (statistics.median(times[method]) for method in ("exact", "curvature"))
    stats = {method: study.statistics() for method, study in studies.items()}
    worst = max(
        abs(stats["exact"][key][name] - stats["curvature"][key][name]) / max(abs(stats["curvature"][key][name]), 1.0)
        for key in ("L", "stop_x", "reach_x", "v_max", "v_foot")
        for name in ("mean", "sd", "p05", "p50", "p95")
    )
    slid_back = sum(result.reversals > 0 for result in studies["exact"].results)
    stops = np.array([result.stop[0] for result in studies["exact"].results if result.stop is not None])
    beyond = [round(float(x), 2) for x in np.percentile(stops, [10, 50, 90])]
    probability = {method: [study.exceedance(x)[0] for x in beyond] for method, study in studies.items()}
    print(f"monte_carlo --method curvature: {curvature:6.2f} s, --method exact: {exact:6.2f} s (medians of {rounds})")
    print(f"  of which drawing and validating the {samples} cases: {drawing:6.2f} s (median of 3)")
    print(f"speed-up: {curvature / exact:.1f}x (target: at least 30x); without the drawing:"
          f" {(curvature - drawing) / max(exact - drawing, 1e-9):.1f}x")  # fmt: skip
    print(f"{slid_back} of {samples} samples slid back; worst statistic difference {worst:.1e} (relative, target 1e-5)")
    print(f"P(stop beyond x = {beyond} m): exact {probability['exact']}, curvature {probability['curvature']}")


def exact_profile_sweep_benchmark(values=1000, scipy_runs=50):
    """issue 23: a 1000-value µ sweep on a profile by --method exact, against scipy's DOP853 on the same line."""
    (case,) = runout.read_cases(str(CASES / "profile-counter-slope.yaml"))
    mus = np.linspace(0.2, 0.6, values)
    results = runout.sweep_mu(case, mus, method="exact")
    sample = list(range(0, values, values // scipy_runs))
    problems = [results[index].case.problem for index in sample]
    sweeps, loops = [], []
    for _ in range(3):  # interleaved, so that both see the same machine
        start = time.perf_counter()
        runout.sweep_mu(case, mus, method="exact")
        sweeps.append(time.perf_counter() - start)
        start = time.perf_counter()
        stops = [scipy_on_profile(problem) for problem in problems]
        loops.append((time.perf_counter() - start) * values / len(sample))
    exact, loop = statistics.median(sweeps), statistics.median(loops)
    ground = case.problem.track.ground
    worst = max(abs(float(ground.position(s)[0]) - results[index].stop[0]) for s, index in zip(stops, sample))
    print(f"\nrunout.sweep_mu --method exact over {values} values of µ on profile-counter-slope: {exact * 1e3:8.1f} ms"
          " (median of 3)")  # fmt: skip
    print(f"loop of scipy DOP853 rtol=1e-8 on the same line: {loop * 1e3:8.1f} ms ({len(sample)} runs scaled, median)")
    print(f"speed-up: {loop / exact:.1f}x (target: at least 100x); worst stop difference {worst:.2g} m")


def many_cases(count: int) -> str:
    """A multi-document file of varied cases: spirals, circles and planes, all µ regimes."""
    rng = np.random.default_rng(2008)
    documents = []
    for index in range(count):
        kind = ("spiral", "circle", "plane")[index % 3]
        mu = float(rng.uniform(0.0, 0.9))
        if kind == "plane":
            track = f"plane: {{slope_deg: {rng.uniform(10, 80):.3f}, height: {rng.uniform(10, 1000):.1f}}}"
            release = ""
        else:
            shape = f"spiral: {{a: {rng.uniform(50, 500):.1f}, k: {rng.uniform(-1, 2):.3f}}}"
            track = shape if kind == "spiral" else f"circle: {{radius: {rng.uniform(10, 1000):.1f}}}"
            release = f"release: {{slope_deg: {rng.uniform(10, 90):.3f}, v0: {rng.uniform(0, 5):.2f}}}\n"
        documents.append(f"name: case {index}\ntrack: {{{track}}}\n{release}friction: {{mu: {mu:.4f}}}\n")
    return "---\n".join(documents)


def command_seconds(arguments, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(arguments, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def batch_benchmark(count=10_000):
    """issue 5: 10,000 cases of one file through `simulate --format jsonl`, and startup."""
    runout = str(Path(sys.executable).with_name("runout"))
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "many.yaml")
        Path(path).write_text(many_cases(count))
        seconds = command_seconds([runout, "simulate", path, "--format", "jsonl"], repeats=3)
    print(f"\n{count} cases in one multi-document file, simulate --format jsonl (median of 3)")
    print(f"wall time {seconds:.2f} s, {seconds / count * 1e3:.2f} ms per case (target: under 10 s)")

    case = str(CASES / "example2-frictional-spiral.yaml")
    baselines, ones = [], []
    for _ in range(21):  # interleaved, so that both see the same machine
        baselines.append(command_seconds([sys.executable, "-c", "import numpy, yaml, click"], repeats=1))
        ones.append(command_seconds([runout, "simulate", case, "--format", "jsonl"], repeats=1))
    baseline, one = statistics.median(baselines), statistics.median(ones)
    print("\nStartup of one call on one case (medians of 21 interleaved runs)")
    print(f"python -c 'import numpy, yaml, click': {baseline * 1e3:6.1f} ms")
    ratio = one / baseline
    print(f"runout simulate example2 --format jsonl: {one * 1e3:6.1f} ms  ratio {ratio:.2f} (target: at most 1.5)")
    flow_benchmark()


def flow_benchmark(repeats=5):
    """The flow-slide to rest (SPEC §4): the 400-element dam break and the 200-element Example 2
    slab, against the single block of the same case by the method of curvature."""
    import runout
    from runout.physics.flow import run_flow
    from runout.physics.runout import solve_curvature

    print(f"\nFlow-slide to rest (median of {repeats} runs), beside the single block released at its top")
    print(f"{'case':34s} {'elements':>8s} {'steps':>6s} {'flow s':>8s} {'block ms':>9s} {'flow/block':>10s}  target")
    for name, target in (("flow-dam-break.yaml", 5.0), ("flow-slide-example2.yaml", 1.0)):
        case = runout.read_cases(str(CASES / name))[0]
        problem = case.flow.problem(case.problem)
        flow = median_seconds(lambda problem=problem: run_flow(problem), repeats)
        block = median_seconds(lambda case=case: solve_curvature([case.problem]), repeats)
        steps = run_flow(problem).steps
        verdict = "ok" if flow < target else "MISSED"
        print(f"{name:34s} {case.flow.elements:8d} {steps:6d} {flow:8.3f} {block * 1e3:9.2f} {flow / block:10.0f}"
              f"  < {target:g} s {verdict}")  # fmt: skip
    from runout.probabilistic import monte_carlo

    base = runout.read_cases(str(CASES / "flow-slide-example2.yaml"))[0]
    uncertain = {"friction.mu": {"dist": "uniform", "low": 0.25, "high": 0.35},
                 "release.thickness": {"dist": "uniform", "low": 5.0, "high": 15.0}}  # fmt: skip
    case = runout.case_from_dict({**base.mapping, "uncertain": uncertain})
    start = time.perf_counter()
    study = monte_carlo(case, 100, seed=1)
    seconds = time.perf_counter() - start
    print(f"probabilistic, 100 samples of the Example 2 slab: {seconds:.2f} s ({seconds / 100 * 1e3:.0f} ms a sample,"
          f" P(front beyond 500 m) = {study.exceedance(500.0)[0]:.2f})")  # fmt: skip


DASK_START = """
import time
start = time.perf_counter()
import distributed
imported = time.perf_counter()
from runout.distributed import local_client
with local_client(2) as client:
    client.submit(int, 1).result()
    up = time.perf_counter()
print(imported - start, up - imported, time.perf_counter() - up)
"""


def dask_start_seconds(repeats=3):
    """What the workers cost whatever they run, in a fresh process (medians): importing
    dask.distributed, starting two local workers (and running a first task), ending them."""
    runs = [subprocess.run([sys.executable, "-c", DASK_START], capture_output=True, text=True, check=True).stdout
            for _ in range(repeats)]  # fmt: skip
    return [statistics.median(float(run.split()[index]) for run in runs) for index in range(3)]


def workers_benchmark(samples=4000, rounds=3):
    """issue 22: a 4,000-sample profile study, `runout probabilistic` in one process against two
    (and four, where the machine has the cores) local Dask workers, interleaved; what the workers
    cost whatever they run; and the size of a chunk's result as it travels (pickled columns).
    With samples at 0.6 ms, 4,000 of them take about as long as the process's own start and
    reading and Dask's: a larger study shows what the workers add."""
    import pickle

    from runout.probabilistic import CHUNK, Plan, run_part

    runout_command = str(Path(sys.executable).with_name("runout"))
    counts = [1, 2] + ([4] if (os.cpu_count() or 1) >= 4 else [])
    with tempfile.TemporaryDirectory() as folder:
        path, ground = Path(folder, "valley.yaml"), CASES / "profile-counter-slope.csv"
        path.write_text(
            f"name: valley with uncertain friction\ntrack: {{profile: {{csv: {ground}}}}}\n"
            "release: {x: 50.0}\nfriction: {mu: 0.3}\nuncertain:\n  friction.mu: {dist: normal, mean: 0.3, sd: 0.03}\n"
        )
        arguments = [runout_command, "probabilistic", str(path), "--samples", str(samples), "--format", "json"]
        times = {count: [] for count in counts}
        for _ in range(rounds):  # interleaved, so that all see the same machine
            for count in counts:
                times[count].append(command_seconds([*arguments, "--workers", str(count)], repeats=1))
        plan = Plan.of(runout.read_cases(str(path))[0], CHUNK, 1, False)
        _, _, columns = run_part(plan, "curvature", runout.api.DEFAULT_TOL, plan.parts()[0])
    print(f"\nrunout probabilistic, {samples} samples on the 2.4 km valley profile, wall time (median of {rounds},"
          f" interleaved; {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f})")  # fmt: skip
    one = statistics.median(times[1])
    for count in counts:
        median = statistics.median(times[count])
        print(f"--workers {count}: {median:6.2f} s, {one / median:4.2f}x one process (target for 2: at least 1.4x)")
    imported, up, down = dask_start_seconds()
    print(f"whatever they run: importing dask.distributed {imported:.2f} s, starting two local workers {up:.2f} s,"
          f" ending them {down:.2f} s (medians of 3, fresh processes)")  # fmt: skip
    print(
        f"a chunk's result pickled: {len(pickle.dumps(columns)) / len(columns):.0f} bytes a run ({len(columns)} runs)"
    )


if __name__ == "__main__":
    main()
