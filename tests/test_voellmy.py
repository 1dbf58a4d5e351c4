"""Voellmy's law (SPEC §3.2), the curvature switch (§3.1) and sweeps over any case key.

References computed here, independently of runout/physics/voellmy.py: the plane's and the
flat's closed forms written out again, scipy's solve_ivp on the equations of motion, and
Heim's line, which a block obeys exactly when the normal force has no curvature term.
"""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import G, plane_slope, spiral_slope
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

import runout
from runout.cli import main
from runout.physics.friction import Coulomb
from runout.physics.runout import Problem, simulate_curvature
from runout.physics.voellmy import Voellmy

SPIRAL = {"spiral": {"a": 200.0, "k": 0.3}}


def voellmy(problem, mu, xi, thickness):
    return Problem(problem.track, Voellmy(mu, xi, thickness), problem.gravity, problem.release_speed)


@pytest.mark.parametrize("v0", [0.0, 3.0, 40.0])
def test_speed_down_a_plane_follows_the_closed_form(v0):
    """v² = v_t² + (v0² − v_t²) e^{−2 g s / (ξ h)}, v_t² = ξ h (sin β − µ cos β); time from tanh."""
    beta, height, mu, xi, h = math.radians(35.0), 120.0, 0.2, 400.0, 2.0
    result, _ = simulate_curvature(voellmy(plane_slope(35.0, height, mu, v0=v0), mu, xi, h))
    length = height / math.sin(beta)
    terminal_sq = xi * h * (math.sin(beta) - mu * math.cos(beta))
    v_foot = math.sqrt(terminal_sq + (v0**2 - terminal_sq) * math.exp(-2 * G * length / (xi * h)))
    assert_allclose(result.v_foot, v_foot, rtol=1e-8)
    # dv/dt = (g / ξh)(v_t² − v²): t = ξh / (g v_t) [artanh(v/v_t) − artanh(v0/v_t)], coth above v_t
    vt = math.sqrt(terminal_sq)

    def primitive(v):
        return math.atanh(v / vt) if v < vt else math.atanh(vt / v)

    assert_allclose(result.t_foot, xi * h / (G * vt) * (primitive(v_foot) - primitive(v0)), rtol=1e-8)


def flat_reference(v_foot, mu, xi, h):
    """Stop distance and time on the flat by scipy, from dv/dt = −g (µ + v² / ξh)."""

    def rhs(t, state):
        return [state[1], -G * (mu + state[1] ** 2 / (xi * h))]

    def stopped(t, state):
        return state[1]

    stopped.terminal, stopped.direction = True, -1
    solution = solve_ivp(rhs, (0, 1e6), [0.0, v_foot], rtol=1e-12, atol=1e-12, events=stopped, dense_output=True)
    return solution.y[0, -1], solution.t[-1], solution.sol


def test_flat_run_out_matches_an_integration_of_the_law():
    mu, xi, h = 0.15, 1200.0, 1.5
    result, _ = simulate_curvature(voellmy(plane_slope(30.0, 300.0, mu), mu, xi, h))
    distance, duration, path = flat_reference(result.v_foot, mu, xi, h)
    assert_allclose(result.s_flat, distance, rtol=1e-9)
    assert_allclose(result.s_flat, xi * h / (2 * G) * math.log1p(result.v_foot**2 / (mu * xi * h)), rtol=1e-12)
    assert_allclose(result.t_stop - result.t_foot, duration, rtol=1e-9)
    times = np.linspace(0.0, duration, 7)
    travelled, speed, _ = result.problem.friction.flat_motion(result.v_foot, G, times)
    assert_allclose(travelled, path(times)[0], rtol=1e-8, atol=1e-8)
    assert_allclose(speed, path(times)[1], rtol=1e-8, atol=1e-8)


def test_frictionless_voellmy_flat_is_unbounded_but_slows():
    law = Voellmy(0.0, 500.0, 2.0)
    assert law.flat_runout(20.0, G) == (math.inf, math.inf)
    travelled, speed, _ = law.flat_motion(20.0, G, np.array([0.0, 10.0]))
    assert_allclose(speed[1], 20.0 / (1 + G * 20.0 * 10.0 / 1000.0), rtol=1e-14)
    assert_allclose(travelled[1], 1000.0 / G * math.log(1 + G * 20.0 * 10.0 / 1000.0), rtol=1e-14)


def spiral_reference(problem):
    """The same run by scipy along the spiral in arc length, with foot and stop events."""
    track, law, g = problem.track, problem.friction, problem.gravity

    def rhs(t, state):
        s, v = state
        slope = float(track.slope(s))
        normal = g * math.cos(slope) + v * v * float(track.curvature(s))
        return [v, g * math.sin(slope) - law.mu * normal - g * v * v / (law.xi * law.thickness)]

    def foot(t, state):
        return state[0] - track.length

    def stop(t, state):
        return state[1]

    def peak(t, state):  # the speed is largest where the acceleration turns negative
        return rhs(t, state)[1]

    foot.terminal = stop.terminal = True
    stop.direction = peak.direction = -1
    initial = [0.0, problem.release_speed]
    events = (foot, stop, peak)
    return solve_ivp(rhs, (0, 1e5), initial, method="DOP853", rtol=1e-12, atol=1e-12, events=events)


@pytest.mark.parametrize(("release_deg", "mu", "xi", "h", "v0"), [
    (45.0, 0.1, 500.0, 5.0, 0.0),     # runs out
    (60.0, 0.3, 200.0, 2.0, 0.0),     # stops on the curve
    (30.0, 0.05, 2000.0, 1.0, 15.0),  # with a release speed
    (90.0, 0.2, 1000.0, 3.0, 0.0),    # vertical start
])  # fmt: skip
def test_spiral_with_voellmy_agrees_with_scipy(release_deg, mu, xi, h, v0):
    problem = voellmy(spiral_slope(200.0, 0.3, release_deg, mu, v0=v0), mu, xi, h)
    result, _ = simulate_curvature(problem)
    reference = spiral_reference(problem)
    reached = reference.t_events[0].size > 0
    assert result.reached_foot == reached
    if reached:
        assert_allclose(result.v_foot, reference.y[1, -1], rtol=1e-6)
        assert_allclose(result.t_foot, reference.t[-1], rtol=1e-6)
    else:
        assert_allclose(result.s_curve, reference.y[0, -1], rtol=1e-6)
        assert_allclose(result.t_stop, reference.t[-1], rtol=1e-6)
    peaks = reference.y_events[2][:, 1] if reference.y_events[2].size else []
    assert_allclose(result.v_max, max(problem.release_speed, reference.y[1, -1], *peaks), rtol=1e-6)


@pytest.mark.parametrize("factory", [
    lambda law: spiral_slope(200.0, 0.3, 45.0, law.mu),
    lambda law: plane_slope(35.0, 100.0, law.mu),
])  # fmt: skip
def test_infinite_xi_is_coulomb(factory):
    coulomb, _ = simulate_curvature(factory(Coulomb(0.3)))
    drag_free, _ = simulate_curvature(voellmy(factory(Coulomb(0.3)), 0.3, 1e14, 1.0))
    for name in ("v_foot", "v_max", "t_foot", "s_flat", "L", "H_over_L", "peak_amplification"):
        assert_allclose(getattr(drag_free, name), getattr(coulomb, name), rtol=1e-9, err_msg=name)


TRACKS = {
    "spiral": {"track": SPIRAL, "release": {"slope_deg": 60.0}},
    "circle": {"track": {"circle": {"radius": 150.0}}, "release": {"slope_deg": 80.0}},
    "polar": {"track": {"polar": {"p1": {"R": 150.0, "theta_deg": 240.0}, "p2": {"R": 420.0, "theta_deg": 290.0}}}},
    "survey": {
        "track": {"survey": {"p1": {"x": 0, "z": 300, "slope_deg": 45}, "p2": {"x": 600, "z": 0, "slope_deg": 0}}}
    },
    "plane": {"track": {"plane": {"slope_deg": 35.0, "height": 100.0}}},
}


@pytest.mark.parametrize("kind", TRACKS)
@pytest.mark.parametrize("mu", [0.2, 0.45])
def test_without_curvature_every_track_obeys_heims_line_exactly(kind, mu):
    """N = W cos β: the friction work is µ W L, so H / L = µ (2.9) wherever the block stops."""
    case = runout.case_from_dict({**TRACKS[kind], "friction": {"mu": mu}, "curvature": False})
    result = runout.simulate(case)
    assert result.released
    assert_allclose(result.H_over_L, mu, rtol=1e-8)
    assert result.to_dict()["curvature"] is False
    with_curvature = runout.simulate(runout.case_from_dict({**TRACKS[kind], "friction": {"mu": mu}}))
    if kind != "plane":
        assert with_curvature.H_over_L > mu * (1 + 1e-3)  # the concave track's extra friction
        assert result.peak_N_over_W < with_curvature.peak_N_over_W


def test_voellmy_case_keys_and_results():
    case = runout.case_from_dict(
        {"track": SPIRAL, "release": {"slope_deg": 45}, "friction": {"phi_deg": 10, "xi": 500, "thickness": 5}}
    )
    record = runout.simulate(case).to_dict()
    assert (record["law"], record["xi"], record["thickness"]) == ("voellmy", 500.0, 5.0)
    assert_allclose(record["mu"], math.tan(math.radians(10)), rtol=1e-15)
    coulomb = runout.simulate(
        runout.case_from_dict({"track": SPIRAL, "release": {"slope_deg": 45}, "friction": {"mu": 0.3}})
    )
    assert (coulomb.to_dict()["law"], coulomb.to_dict()["xi"]) == ("coulomb", None)


@pytest.mark.parametrize(("friction", "message"), [
    ({"mu": 0.1, "xi": 500}, "friction.thickness: is required with friction.xi"),
    ({"mu": 0.1, "thickness": 5}, "friction.xi: is required with friction.thickness"),
    ({"mu": 0.1, "xi": 0, "thickness": 5}, "friction.xi: 0 is out of range: a turbulence coefficient > 0"),
    ({"mu": 0.1, "xi": 500, "thickness": -1}, "friction.thickness: -1 is out of range"),
])  # fmt: skip
def test_voellmy_input_errors_name_the_key(friction, message):
    with pytest.raises(runout.CaseError, match=message):
        runout.case_from_dict({"track": SPIRAL, "release": {"slope_deg": 45}, "friction": friction})


def test_curvature_must_be_a_boolean():
    with pytest.raises(runout.CaseError, match="curvature: must be true or false, got 'no'"):
        runout.case_from_dict(
            {"track": SPIRAL, "release": {"slope_deg": 45}, "friction": {"mu": 0.3}, "curvature": "no"}
        )


def test_exact_method_refuses_voellmy_on_a_curved_track(tmp_path):
    path = tmp_path / "v.yaml"
    path.write_text(
        "track: {spiral: {a: 200, k: 0.3}}\nrelease: {slope_deg: 45}\nfriction: {mu: 0.1, xi: 500, thickness: 5}\n"
    )
    result = CliRunner().invoke(main, ["simulate", str(path), "--method", "exact", "--format", "jsonl"])
    assert result.exit_code == 1
    assert "--method exact needs Coulomb friction" in result.stderr


def invoke(*args):
    return CliRunner().invoke(main, list(args))


def test_sweep_over_xi_runs_in_lockstep_and_approaches_coulomb(tmp_path):
    path = tmp_path / "v.yaml"
    path.write_text(
        "track: {spiral: {a: 200, k: 0.3}}\nrelease: {slope_deg: 45}\nfriction: {mu: 0.1, xi: 500, thickness: 5}\n"
    )
    result = invoke("sweep", str(path), "--param", "friction.xi", "--values", "100,500,2000,1e13", "--format", "jsonl")
    assert result.exit_code == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert [row["value"] for row in rows] == [100.0, 500.0, 2000.0, 1e13]
    lengths = [row["L"] for row in rows]
    assert lengths == sorted(lengths)  # less drag, longer run-out
    coulomb = runout.simulate(
        runout.case_from_dict({"track": SPIRAL, "release": {"slope_deg": 45}, "friction": {"mu": 0.1}})
    )
    assert_allclose(lengths[-1], coulomb.L, rtol=1e-9)


def test_sweep_reports_a_value_the_case_cannot_take_and_keeps_the_others():
    result = invoke("sweep", "cases/voellmy-rock-avalanche.yaml", "--param", "friction.thickness", "--values", "-1,5",
                    "--format", "jsonl")  # fmt: skip
    assert result.exit_code == 1
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert [(row["value"], row["motion"]) for row in rows] == [(-1.0, "error"), (5.0, "runs out")]
    assert rows[0]["error"].startswith("friction.thickness: -1 is out of range")
    assert "friction.thickness: -1 is out of range" in result.stderr


def test_sweep_swaps_keys_that_stand_for_one_another(tmp_path):
    path = tmp_path / "phi.yaml"
    path.write_text("track: {plane: {slope_deg: 35, height: 100}}\nfriction: {phi_deg: 20}\n")
    result = invoke("sweep", str(path), "--param", "friction.mu", "--min", "0.1", "--max", "0.5", "--steps", "3",
                    "--format", "jsonl")  # fmt: skip
    assert result.exit_code == 0, result.stderr
    ratios = [json.loads(line)["H_over_L"] for line in result.stdout.splitlines()]
    assert_allclose(ratios, [0.1, 0.3, 0.5], rtol=1e-8)  # a plane obeys Heim's line


def test_sweep_names_an_unknown_key():
    """No value would do: a usage error (exit 2), said once."""
    result = invoke("sweep", "cases/planar-incline.yaml", "--param", "friction.xii", "--values", "1,2")
    assert result.exit_code == 2
    assert result.stderr.count("friction.xii: unknown key; did you mean 'xi'?") == 1
    result = invoke("sweep", "cases/planar-incline.yaml", "--param", "name", "--values", "1,2")
    assert result.exit_code == 2
    assert "name is not a numeric key of the case" in result.stderr


def test_sweep_mu_keeps_the_drag():
    case = runout.read_cases("cases/voellmy-rock-avalanche.yaml")[0]
    results = runout.sweep_mu(case, [0.1, 0.2])
    assert [result.case.problem.friction for result in results] == [Voellmy(0.1, 500.0, 5.0), Voellmy(0.2, 500.0, 5.0)]
    assert_allclose(results[0].L, runout.simulate(case).L, rtol=1e-15)


@pytest.mark.parametrize(("slope_deg", "height", "v0"), [(35.0, 120.0, 0.0), (35.0, 120.0, 60.0), (10.0, 20.0, 20.0)])
def test_exact_method_on_a_plane_with_voellmy_is_its_closed_form(slope_deg, height, v0):
    """--method exact on a Voellmy plane (accelerating, decelerating above v_t, stopping on the incline)
    agrees with the integrator."""
    plane = {"plane": {"slope_deg": slope_deg, "height": height}}
    friction = {"mu": 0.3, "xi": 400, "thickness": 2}
    case = runout.case_from_dict({"track": plane, "release": {"v0": v0}, "friction": friction})
    exact, integrated = runout.simulate(case, method="exact"), runout.simulate(case)
    assert exact.method == "exact"
    for name in ("v_foot", "v_max", "t_foot", "t_stop", "s_curve", "L"):
        expected = getattr(integrated, name)
        if expected is None:
            assert getattr(exact, name) is None
        else:
            assert_allclose(getattr(exact, name), expected, rtol=1e-8, err_msg=name)
