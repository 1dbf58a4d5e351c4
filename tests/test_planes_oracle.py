"""Tests of the planes oracle itself (tests/planes_oracle.py): closed forms, Heim's line, the
corner rules as the r -> 0 limit of tangent arcs integrated by solve_ivp, the V-notch, the
reach, the foot, flights and bounces, and the table of tests/sparse_surveys.py.

Convergence seen (stop of the rounded model minus the oracle's, m; run with -s to print):

    r [m]                       4          2          1        0.5
    concave, Coulomb      +0.07368   +0.03684   +0.01842   +0.00921   (ratio 2.000)
    concave, Voellmy      +0.00740   +0.00366   +0.00182   +0.00091   (ratio 2.01)
    concave valley (1 rev)  -0.4433    -0.2217    -0.1108    -0.0554   (ratio 2.000)
    convex lip: landing x  -1.103     -0.551     -0.276     -0.138    (lift-off at the arc)
"""

import json
import math
import random

import mpmath
import planes_oracle as po
import pytest
import sparse_surveys as ss
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

G = 9.81


# ---------------------------------------------------------------------------------------
# closed forms
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("curvature", [True, False])
def test_coulomb_plane_into_the_flat_closed_form(curvature):
    mu, H, Lp = 0.3, 100.0, 200.0
    beta = math.atan(H / Lp)
    s = math.hypot(H, Lp)
    v1 = math.sqrt(2 * G * s * (math.sin(beta) - mu * math.cos(beta)))
    v_after = v1 * math.exp(-mu * beta) if curvature else v1
    s_flat = v_after**2 / (2 * mu * G)
    t = 2 * s / v1 + v_after / (mu * G)
    r = po.run([[0, H], [Lp, 0]], mu, curvature=curvature)
    assert r["end"] == "flat"
    assert r["stop"]["x"] == pytest.approx(Lp + s_flat, rel=1e-13)
    assert r["stop"]["z"] == 0.0
    assert r["t_stop"] == pytest.approx(t, rel=1e-13)
    assert r["v_foot"] == pytest.approx(v_after, rel=1e-13)
    assert r["foot_x"] == Lp
    assert r["v_max"] == pytest.approx(v1, rel=1e-13)
    assert r["reversals"] == 0 and r["flights"] == []
    assert r["L"] == pytest.approx(Lp + s_flat, rel=1e-13) and r["H"] == H


def test_voellmy_terminal_speed_on_a_long_plane():
    mu, xi, h = 0.1, 500.0, 5.0
    deg, Lx = 30.0, 5000.0
    beta = math.radians(deg)
    a = G * (math.sin(beta) - mu * math.cos(beta))
    c = G / (xi * h)
    s = Lx / math.cos(beta)
    r = po.run([[0, Lx * math.tan(beta)], [Lx, 0]], mu, xi=xi, thickness=h)
    v_end = math.sqrt(a / c * (1 - math.exp(-2 * c * s)))
    assert r["v_max"] == pytest.approx(v_end, rel=1e-13)
    assert r["v_max"] == pytest.approx(math.sqrt(a / c), rel=1e-9)  # at terminal speed
    v_after = v_end * math.exp(-mu * beta)
    assert r["v_foot"] == pytest.approx(v_after, rel=1e-13)
    s_flat = xi * h / (2 * G) * math.log(1 + v_after**2 / (mu * xi * h))
    assert r["stop"]["x"] == pytest.approx(Lx + s_flat, rel=1e-13)


def _t_mp(v0, b, s_end, mu, c, stop, g=G):
    """The time in 30 digits: to a stop, the quadrature of dv/(c v^2 - a) from 0 to v0 (no
    singularity); else of ds/v(s) over [0, s_end] (tanh-sinh copes with the 1/sqrt(s) of a
    start from rest)."""
    mpmath.mp.dps = 30
    a = g * (mpmath.sin(b) - mu * mpmath.cos(b))
    v0 = mpmath.mpf(v0)
    if stop:
        return mpmath.quad(lambda v: 1 / (c * v * v - a), [0, v0])

    def v(s):
        if c == 0:
            return mpmath.sqrt(v0**2 + 2 * a * s)
        return mpmath.sqrt(v0**2 * mpmath.exp(-2 * c * s) - (a / c) * mpmath.expm1(-2 * c * s))

    return mpmath.quad(lambda s: 1 / v(s), [0, s_end])


# no shrinking: each example costs a 30-digit quadrature
@settings(max_examples=120, deadline=None, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(
    v0=st.just(0.0) | st.floats(0.01, 60.0),
    bdeg=st.floats(-70.0, 70.0),
    s_len=st.floats(0.5, 800.0),
    mu=st.just(0.0) | st.floats(0.001, 1.0),
    voellmy=st.booleans(),
    xih=st.floats(200.0, 10000.0),
)
def test_plane_advance_against_quadrature(v0, bdeg, s_len, mu, voellmy, xih):
    b = math.radians(bdeg)
    c = G / xih if voellmy else 0.0
    a = G * (math.sin(b) - mu * math.cos(b))
    if v0 == 0 and a <= 0:
        return
    kind, val, t = po.plane_advance(v0, b, s_len, mu, c)
    if kind == "stop":
        assert a < 0 and val <= s_len
        s_end = val
        if c == 0:
            assert val == pytest.approx(v0 * v0 / (-2 * a), rel=1e-13)
        else:
            assert val == pytest.approx(math.log1p(v0 * v0 * c / -a) / (2 * c), rel=1e-13)
    else:
        assert kind == "end"
        s_end = s_len
        v1sq = v0 * v0 + 2 * a * s_len if c == 0 else (a / c + (v0 * v0 - a / c) * math.exp(-2 * c * s_len))
        assert val == pytest.approx(math.sqrt(v1sq), rel=1e-11, abs=1e-12)
    ref = float(_t_mp(v0, b, s_end, mu, c, kind == "stop"))
    assert t == pytest.approx(ref, rel=1e-9)


def test_voellmy_speed_solves_the_equation_of_motion():
    # dv/dt = a - c v^2 integrated in time by solve_ivp: position and speed at t agree
    for bdeg, v0 in [(35.0, 0.0), (35.0, 80.0), (5.0, 30.0), (-20.0, 40.0)]:
        b, mu, c = math.radians(bdeg), 0.12, G / 2500.0
        a = G * (math.sin(b) - mu * math.cos(b))
        kind, val, t = po.plane_advance(v0, b, 300.0, mu, c)
        sol = solve_ivp(
            lambda _t, y, a=a, c=c: [y[1], a - c * y[1] ** 2],
            (0, t),
            [0.0, v0],
            rtol=1e-12,
            atol=1e-12,
            method="DOP853",
        )
        s_t, v_t = sol.y[:, -1]
        if kind == "end":
            assert s_t == pytest.approx(300.0, rel=1e-9)
            assert v_t == pytest.approx(val, rel=1e-9)
        else:
            assert s_t == pytest.approx(val, rel=1e-9)
            assert abs(v_t) < 1e-6


# ---------------------------------------------------------------------------------------
# Heim's line: curvature off and a one-way run, H/L = mu exactly on any polyline
# ---------------------------------------------------------------------------------------


@st.composite
def descending_polylines(draw):
    mu = draw(st.floats(0.05, 1.0))
    n = draw(st.integers(1, 8))
    slopes = [draw(st.floats(0.5, 80.0)) for _ in range(n)]
    first = math.degrees(math.atan(mu)) + draw(st.floats(0.5, 30.0))
    slopes[0] = min(first, 85.0)
    pts = [[0.0, 0.0]]
    for deg in slopes:
        dx = draw(st.floats(2.0, 400.0))
        x, z = pts[-1]
        pts.append([x + dx, z - dx * math.tan(math.radians(deg))])
    zmin = pts[-1][1]
    pts = [[x, z - zmin] for x, z in pts]  # ends at z = 0, then the flat
    # the same planes with the slopes in decreasing order: every corner concave
    conc = [[0.0, 0.0]]
    for (x0, z0), (x1, z1) in sorted(
        zip(pts, pts[1:]), key=lambda seg: (seg[0][1] - seg[1][1]) / (seg[1][0] - seg[0][0]), reverse=True
    ):
        conc.append([conc[-1][0] + x1 - x0, conc[-1][1] + z1 - z0])
    return pts, conc, mu


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(descending_polylines())
def test_heim_line_curvature_off(case):
    pts, conc, mu = case
    for p in (pts, conc):
        r = po.run(p, mu, curvature=False)
        assert r["end"] in ("rest", "flat")
        assert r["reversals"] == 0 and r["flights"] == []
        assert r["H"] == pytest.approx(mu * r["L"], rel=1e-10, abs=1e-9)
    # with curvature on and every corner concave: no flight, a shorter run, H/L >= mu
    ron = po.run(conc, mu, curvature=True)
    assert ron["flights"] == [] and ron["reversals"] == 0
    assert ron["L"] <= r["L"] * (1 + 1e-12)
    assert ron["H"] >= mu * ron["L"] * (1 - 1e-12)


def test_heim_line_survey_with_a_bench():
    s = ss.BY_NAME["slope with a bench (curvature off)"]
    r = po.run_survey(s)
    assert r["reversals"] == 0 and r["flights"] == []
    assert r["H"] / r["L"] == pytest.approx(s["friction"]["mu"], rel=1e-12)


# ---------------------------------------------------------------------------------------
# the corner rules as the limit of rounded corners
# ---------------------------------------------------------------------------------------

CONCAVE = {
    "concave, Coulomb": dict(points=[[0, 400], [60, 300], [160, 200], [300, 130], [500, 100]], mu=0.4),
    "concave, Voellmy": dict(
        points=[[0, 600], [150, 450], [400, 300], [800, 200], [1200, 170]], mu=0.12, xi=500.0, thickness=5.0
    ),
    "concave valley": dict(points=[[0, 300], [200, 100], [300, 95], [450, 200]], mu=0.3),
}
RADII = [4.0, 2.0, 1.0, 0.5]


@pytest.mark.parametrize("name", list(CONCAVE))
def test_concave_corners_are_the_limit_of_tangent_arcs(name):
    kw = CONCAVE[name]
    sharp = po.run(**kw)
    errs, terrs = [], []
    for r in RADII:
        rd = po.run_rounded(r=r, **kw)
        assert rd["end"] == sharp["end"]
        assert rd["reversals"] == sharp["reversals"]
        assert rd["flights"] == []
        errs.append(rd["stop"]["x"] - sharp["stop"]["x"])
        terrs.append(rd["t_stop"] - sharp["t_stop"])
    print(f"\n{name}: stop(r) - stop(sharp) for r = {RADII}: {[f'{e:+.6f}' for e in errs]}")
    print(f"   t_stop(r) - t_stop(sharp): {[f'{e:+.2e}' for e in terrs]}")
    # first order in r: halving r halves the error, and the error vanishes with r
    for e1, e2 in zip(errs, errs[1:]):
        assert 1.9 < e1 / e2 < 2.1
    for e1, e2 in zip(terrs, terrs[1:]):
        assert 1.8 < e1 / e2 < 2.2
    assert abs(errs[-1]) < 0.06
    # Richardson: the extrapolation to r = 0 is the oracle's stop
    assert abs(2 * errs[-1] - errs[-2]) < 2e-5


def test_concave_corner_factor_is_what_the_arc_limit_needs():
    # the same check must fail for a wrong corner factor: without it (v unchanged) the sharp
    # stop is off the rounded limit by far more than the rounding's first-order term
    kw = CONCAVE["concave, Coulomb"]
    wrong = po.run(curvature=False, **kw)["stop"]["x"]
    e1 = po.run_rounded(r=1.0, **kw)["stop"]["x"]
    e05 = po.run_rounded(r=0.5, **kw)["stop"]["x"]
    limit = 2 * e05 - e1
    assert abs(limit - po.run(**kw)["stop"]["x"]) < 1e-5
    assert abs(limit - wrong) > 10.0


LIP = dict(points=[[0, 400.0], [200, 306.7], [360, 78.2], [780, 69.8]], mu=0.2, v0=2.0)


def test_convex_corner_taken_fast_flies_from_the_arc_and_lands_where_the_oracle_does():
    sharp = po.run(**LIP)
    f = sharp["flights"][0]
    assert f["takeoff"]["x"] == 200.0 and f["landing"]["v_normal"] > 50
    lands, vns = [], []
    for r in RADII + [0.25]:
        rd = po.run_rounded(r=r, **LIP)
        lo = rd["liftoffs"][0]
        xa, xb = lo["arc_x"]
        assert lo["piece"] == "arc" and xa - 1e-9 <= lo["x"] <= xb
        assert 200.0 - lo["x"] <= r * math.tan(abs(math.atan(230.0 / 160.0) - math.atan(93.3 / 200.0)) / 2) + 1e-9
        fr = rd["flights"][0]
        lands.append(fr["landing"]["x"] - f["landing"]["x"])
        vns.append(fr["landing"]["v_normal"] - f["landing"]["v_normal"])
    print(f"\nlip: landing x(r) - landing x(sharp): {[f'{e:+.4f}' for e in lands]}")
    print(f"     v_normal(r) - v_normal(sharp): {[f'{e:+.5f}' for e in vns]}")
    for e1, e2 in zip(lands, lands[1:]):
        assert 1.9 < e1 / e2 < 2.1
    for e1, e2 in zip(vns, vns[1:]):
        assert 1.9 < e1 / e2 < 2.1
    assert abs(lands[-1]) < 0.1


def test_convex_arc_taken_slowly_lifts_off_where_the_normal_force_vanishes():
    # a level run at 5.9 m/s onto a 30° slope: with r = 4 m the block stays on the arc until
    # v^2/r = g cos(beta) (the N = 0 event inside the arc); as r -> 0 it lifts at the corner
    pts = [[0, 100.0], [50, 100.0], [150, 100 - 100 * math.tan(math.radians(30))], [400, 40.0]]
    kw = dict(points=pts, mu=0.02, release_x=10.0, v0=7.1)
    rd = po.run_rounded(r=4.0, **kw)
    lo = rd["liftoffs"][0]
    xa, xb = lo["arc_x"]
    assert xa < lo["x"] < xb
    pc = rd["rounded"].pieces[lo["k"]]
    beta = -pc.theta(pc.S_of_x(lo["x"]))
    assert lo["v"] ** 2 / pc.r == pytest.approx(G * math.cos(beta), rel=1e-7)
    sharp = po.run(**kw)
    assert sharp["flights"][0]["takeoff"]["x"] == 50.0
    d = [
        abs(po.run_rounded(r=r, **kw)["flights"][0]["landing"]["x"] - sharp["flights"][0]["landing"]["x"])
        for r in (0.1, 0.05, 0.025)
    ]
    assert d[0] > d[1] > d[2] and d[2] < 0.05


# ---------------------------------------------------------------------------------------
# V-notch, reversals, reach
# ---------------------------------------------------------------------------------------


def test_v_notch_rests_at_the_corner_after_finite_reversals():
    s = ss.BY_NAME["V-notch"]
    mu = s["friction"]["mu"]
    r = po.run_survey(s)
    assert r["end"] == "rest"
    assert 1 < r["reversals"] < po.MAX_REVERSALS
    assert r["stop"] == {"x": 150.0, "z": 74.1}
    # the turns alternate sides of the notch
    sides = [t["x"] > 150.0 for t in r["turns"]]
    assert all(a != b for a, b in zip(sides, sides[1:]))
    # the rule: at the last pass the climb ahead is below 1 cm, at the passes before not
    concave = [e for e in r["events"] if e[0] == "concave" and e[1] == 150.0]
    assert r["events"][-1][0] == "v-notch rest"

    def climb(v, side_right):
        b2 = -math.atan((97.5 - 74.1) / 33.3) if side_right else -math.atan(31.5 / 37.5)
        return v * v / (2 * G * (math.sin(-b2) + mu * math.cos(b2)))

    for k, e in enumerate(concave):
        e_climb = climb(e[5], k % 2 == 0)
        assert (e_climb < 0.01) == (k == len(concave) - 1)
    # rounded: it settles on the notch's arc, ever closer to the corner
    d = [abs(po.run_rounded_survey(s, r)["stop"]["x"] - 150.0) for r in (2.0, 1.0, 0.5)]
    assert d[0] > d[1] > d[2] and d[1] < 1.0


def test_frictionless_hollow_oscillates():
    r = po.run([[0, 100], [100, 0], [200, 100]], 0.0, release_x=10.0)
    assert r["end"] == "oscillating"
    assert r["reversals"] == po.MAX_REVERSALS
    assert r["stop"] is None
    # no energy is lost: every turn at the release height
    assert all(t["z"] == pytest.approx(90.0, abs=1e-9) for t in r["turns"])


def test_counter_slope_turn_closed_form_and_reach_is_the_first_turn():
    mu, v0 = 0.2, 20.0
    pts = [[0, 0], [100, 0], [300, 100]]
    r = po.run(pts, mu, release_x=50.0, v0=v0)
    b2 = math.atan(0.5)
    v1 = math.sqrt(v0**2 - 2 * mu * G * 50)
    t1 = 2 * 50 / (v0 + v1)
    v1c = v1 * math.exp(-mu * b2)
    s_up = v1c**2 / (2 * G * (math.sin(b2) + mu * math.cos(b2)))
    turn_x = 100 + s_up * math.cos(b2)
    t_turn = t1 + 2 * s_up / v1c
    assert r["reversals"] == 1
    assert r["turns"][0]["x"] == pytest.approx(turn_x, rel=1e-13)
    assert r["turns"][0]["t"] == pytest.approx(t_turn, rel=1e-13)
    assert r["reach"] == r["turns"][0]
    # back down and across the level: rests at 100 - v^2/(2 mu g)
    vb = math.sqrt(2 * G * s_up * (math.sin(b2) - mu * math.cos(b2))) * math.exp(-mu * b2)
    assert r["stop"]["x"] == pytest.approx(100 - vb**2 / (2 * mu * G), rel=1e-12)
    assert r["end"] == "rest"


def test_reach_of_the_valley_survey_is_its_first_turn():
    r = po.run_survey(ss.BY_NAME["valley with a counter-slope"])
    assert r["reversals"] >= 1
    assert r["reach"] == r["turns"][0]
    assert r["reach"]["x"] > r["stop"]["x"]
    assert r["reach"]["x"] > r["foot_x"]


def test_reach_is_the_stop_without_a_turn():
    r = po.run_survey(ss.BY_NAME["cliff onto talus onto fan"])
    assert r["reversals"] == 0
    assert r["reach"]["x"] == r["stop"]["x"] and r["reach"]["t"] == r["t_stop"]


# ---------------------------------------------------------------------------------------
# flights and bounces
# ---------------------------------------------------------------------------------------

CLIFF = [[0, 100.0], [100, 100.0], [101, 0.0], [400, 0.0]]


def test_flight_off_a_cliff_closed_form():
    mu, v0 = 0.05, 20.0
    r = po.run(CLIFF, mu, release_x=0.0, v0=v0)
    v = math.sqrt(v0**2 - 2 * mu * G * 100)
    tf = math.sqrt(2 * 100 / G)
    (f,) = r["flights"]
    assert f["takeoff"] == {
        "x": 100.0,
        "z": 100.0,
        "v": pytest.approx(v, rel=1e-14),
        "t": pytest.approx(2 * 100 / (v0 + v), rel=1e-14),
    }
    L = f["landing"]
    assert L["x"] == pytest.approx(100 + v * tf, rel=1e-13)
    assert L["z"] == 0.0
    assert L["t"] - f["takeoff"]["t"] == pytest.approx(tf, rel=1e-13)
    assert L["v_normal"] == pytest.approx(G * tf, rel=1e-13)
    assert L["v_in"] == pytest.approx(math.hypot(v, G * tf), rel=1e-13)
    assert L["v_out"] == pytest.approx(v, rel=1e-13)
    assert r["stop"]["x"] == pytest.approx(100 + v * tf + v * v / (2 * mu * G), rel=1e-13)
    assert r["v_max"] == pytest.approx(math.hypot(v, G * tf), rel=1e-13)
    assert r["v_max_ground"] == pytest.approx(v0)
    # the foot (100: its +x plane falls; 101: level) is flown over: speed there in flight
    assert r["foot_x"] == 101.0
    t_foot = 1.0 / v
    assert r["v_foot"] == pytest.approx(math.hypot(v, G * t_foot), rel=1e-13)


def test_bounces_on_a_level_floor():
    mu, v0, en, et = 0.05, 20.0, 0.5, 0.9
    r = po.run(CLIFF, mu, release_x=0.0, v0=v0, restitution={"normal": en, "tangential": et})
    vx = math.sqrt(v0**2 - 2 * mu * G * 100)
    vn = G * math.sqrt(2 * 100 / G)
    x = 100 + vx * math.sqrt(2 * 100 / G)
    expect = []
    while True:
        bounce = en * vn > 0.1
        expect.append((x, vn, bounce))
        if not bounce:
            break
        vx, vn = et * vx, en * vn
        x += vx * 2 * vn / G
    assert len(r["flights"]) == len(expect)
    for f, (xe, vne, be) in zip(r["flights"], expect):
        assert f["landing"]["x"] == pytest.approx(xe, rel=1e-12)
        assert f["landing"]["v_normal"] == pytest.approx(vne, rel=1e-12)
        assert f["landing"]["bounce"] == be
    assert r["stop"]["x"] == pytest.approx(x + (et * vx) ** 2 / (2 * mu * G), rel=1e-12)


def test_at_most_fifty_bounces_at_one_landing():
    # e_n = 0.95 from 44 m/s: about 120 bounces before e_n v_n < 0.1; after 50 it slides
    r = po.run(CLIFF, 0.5, release_x=0.0, v0=40.0, restitution=(0.95, 1.0))
    assert len(r["flights"]) == po.MAX_BOUNCES + 1
    assert [f["landing"]["bounce"] for f in r["flights"]] == [True] * 50 + [False]


def test_landing_on_a_steep_counter_slope_slides_back_without_a_reversal():
    # off a cliff onto the far wall of a narrow gully: the velocity's part along the wall
    # points down it (-x), so the block slides back down; that is no reversal (no v = 0)
    mu, v0 = 0.3, 20.0
    pts = [[0, 100.0], [50, 100.0], [51, 0.0], [60, 0.0], [70, 120.0]]
    r = po.run(pts, mu, release_x=0.0, v0=v0)
    v = math.sqrt(v0**2 - 2 * mu * G * 50)
    # 100 - g t^2/2 = 12 (50 + v t - 60)
    t = (-12 * v + math.sqrt(144 * v * v + 2 * G * 220)) / G
    (f,) = r["flights"]
    L = f["landing"]
    assert L["x"] == pytest.approx(50 + v * t, rel=1e-13)
    bw = -math.atan(12.0)
    vt = v * math.cos(bw) + (-G * t) * (-math.sin(bw))
    vn = v * math.sin(bw) + (-G * t) * math.cos(bw)
    assert vt < 0
    assert L["v_out"] == pytest.approx(-vt, rel=1e-13)
    assert L["v_normal"] == pytest.approx(-vn, rel=1e-13)
    after = r["events"][r["events"].index(("takeoff", 50.0, 100.0, f["takeoff"]["t"], f["takeoff"]["v"])) + 1]
    assert after[0] == "concave" and after[1] == 60.0 and after[4] > L["v_out"]
    assert r["reach"] == {"x": L["x"], "z": L["z"], "t": L["t"]}
    assert r["reversals"] == len(r["turns"]) == 2
    assert 51.0 <= r["stop"]["x"] <= 60.0


def test_a_flight_lands_on_the_flat_beyond_the_survey():
    # a short survey ending at a lip: the flight lands on the horizontal extension
    pts = [[0, 50.0], [40, 30.0], [41, 0.0]]
    r = po.run(pts, 0.4, release_x=0.0)
    assert r["flights"] and r["flights"][-1]["landing"]["z"] == 0.0
    assert r["flights"][-1]["landing"]["x"] > 41.0
    assert r["end"] == "flat"


# ---------------------------------------------------------------------------------------
# release, ends, foot
# ---------------------------------------------------------------------------------------


def test_release_rules():
    pts = [[0, 100.0], [100, 90.0], [200, 0.0], [300, 0.0]]
    assert po.run(pts, 0.3, release_x=50.0)["end"] == "no release"  # 5.7° held
    assert po.run(pts, 0.3, release_x=100.0)["end"] != "no release"  # +x side: 42°
    r = po.run(pts, 0.3, release_x=50.0, v0=5.0)
    assert r["end"] == "rest" and r["stop"]["x"] < 100.0  # stops on 5.7°
    assert po.run([[0, 0.0], [100, 0.0], [200, 20.0]], 0.3, release_x=100.0)["end"] == "no release"  # rises, held
    with pytest.raises(ValueError):
        po.run([[0, 0.0], [100, 0.0], [200, 90.0]], 0.3, release_x=150.0)  # rises, not held
    nr = po.run(pts, 0.3, release_x=50.0)
    assert nr["stop"]["x"] == 50.0 and nr["L"] == 0.0 and nr["H"] == 0.0


def test_frictionless_flat_is_unbounded():
    r = po.run([[0, 100.0], [100, 0.0]], 0.0)
    assert r["end"] == "unbounded" and r["stop"] is None and r["reach"] is None
    r = po.run([[0, 100.0], [100, 0.0]], 0.0, xi=500.0, thickness=2.0)
    assert r["end"] == "unbounded"


def test_sliding_back_past_the_first_point_rests_on_the_flat_before_it():
    r = po.run([[0, 0.0], [50, 40.0], [60, 40.0]], 0.3, release_x=0.0, v0=15.0)
    assert r["reversals"] == 1 and r["end"] == "flat" and r["stop"]["x"] < 0.0


@pytest.mark.parametrize(
    "points, x_r, foot",
    [
        ([[0, 100], [100, 0], [200, 0]], 0.0, 100.0),  # slope, then level
        ([[0, 100], [50, 50], [60, 50.5], [100, 10], [200, 10]], 0.0, 100.0),  # 0.5 m wiggle
        ([[0, 100], [50, 50], [60, 51.0], [100, 10], [200, 10]], 0.0, 50.0),  # 1 m rise counts
        ([[0, 100], [50, 50], [60, 50.3], [70, 49.5]], 0.0, 50.0),  # neither: counts
        ([[0, 100], [50, 50], [100, 10]], 0.0, 100.0),  # none: the last
        ([[0, 100], [50, 50], [60, 50], [100, 0], [200, 0]], 55.0, 100.0),  # downhill only
    ],
)
def test_foot_rule(points, x_r, foot):
    X = [p[0] for p in points]
    Z = [float(p[1]) for p in points]
    assert X[po.foot_index(X, Z, x_r)] == foot


def test_v_foot_is_the_speed_after_the_foot_corner():
    r = po.run_survey(ss.BY_NAME["valley with a counter-slope"])
    assert r["foot_x"] == 450.0
    corner = [e for e in r["events"] if e[0] == "concave" and e[1] == 450.0][0]
    assert r["v_foot"] == corner[5] and corner[5] < corner[4]


# ---------------------------------------------------------------------------------------
# the surveys and their table
# ---------------------------------------------------------------------------------------


def test_surveys_are_sparse_field_surveys():
    assert len(ss.SURVEYS) >= 8
    for s in ss.SURVEYS:
        assert 5 <= len(s["points"]) <= 40
        xs = [p[0] for p in s["points"]]
        assert all(b > a for a, b in zip(xs, xs[1:]))
        assert 50 <= xs[-1] - xs[0] <= 2000
        case = ss.as_case(s)
        assert set(case) <= {"name", "track", "release", "friction", "restitution", "curvature"}
        assert case["track"]["profile"]["points"] == [list(map(float, p)) for p in s["points"]]
        json.dumps(case)
    kinds = {s["name"]: s for s in ss.SURVEYS}
    assert any(s["release"].get("v0", 0) > 0 for s in ss.SURVEYS)
    assert any(s["release"].get("v0", 0) == 0 for s in ss.SURVEYS)
    assert any(s.get("restitution", {}).get("normal") == 0.3 for s in ss.SURVEYS)
    assert any(s.get("curvature") is False for s in ss.SURVEYS)
    assert kinds["Voellmy rock avalanche"]["friction"] == {"mu": 0.1, "xi": 500.0, "thickness": 5.0}


def test_as_case_dumps_to_yaml():
    yaml = pytest.importorskip("yaml")
    s = ss.BY_NAME["quarry benches"]
    back = yaml.safe_load(yaml.safe_dump(ss.as_case(s)))
    assert back["restitution"] == {"normal": 0.3, "tangential": 0.8}
    assert back["track"]["profile"]["points"][1] == [4.4, 87.9]


@pytest.mark.parametrize("name", [s["name"] for s in ss.SURVEYS])
def test_table_of_the_surveys(name):
    s = ss.BY_NAME[name]
    row = ss.TABLE[name]
    r = po.run_survey(s)
    assert r["end"] == row["end"]
    assert r["stop"]["x"] == pytest.approx(row["stop_x"], abs=1e-4)
    assert r["reversals"] == row["reversals"]
    assert len(r["flights"]) == row["n_flights"]
    big = [
        (f["takeoff"]["x"], f["landing"]["x"], f["landing"]["v_normal"])
        for f in r["flights"]
        if f["landing"]["v_normal"] > 0.5
    ]
    assert len(big) == len(row["flights"])
    for got, want in zip(big, row["flights"]):
        assert got == pytest.approx(want, abs=0.01)
    rd = po.run_rounded_survey(s, 1.0)
    assert abs(rd["stop"]["x"] - r["stop"]["x"]) == pytest.approx(row["shift_r1"], abs=1e-3)
    assert rd["reversals"] == row["reversals_r1"]
    # the kinds the brief asks for
    if name == "valley with a counter-slope":
        assert r["reversals"] >= 1
    if name == "chute, lip and wall":
        assert any(f["takeoff"]["x"] == 200.0 and f["landing"]["v_normal"] > 20 for f in r["flights"])
    if name == "V-notch":
        assert r["stop"]["x"] == 150.0


def _random_case(seed):
    rnd = random.Random(seed)
    pts = [[0.0, 0.0]]
    for _ in range(rnd.randint(1, 6)):
        dx = rnd.uniform(20, 200)
        pts.append([pts[-1][0] + dx, pts[-1][1] - dx * math.tan(math.radians(rnd.uniform(-40, 70)))])
    voellmy = rnd.random() < 0.3
    return dict(
        points=pts,
        mu=rnd.uniform(0.1, 0.8),
        xi=500.0 if voellmy else None,
        thickness=5.0 if voellmy else None,
        release_x=rnd.uniform(pts[0][0] + 1, pts[-1][0] - 1),
        v0=rnd.choice([0.0, rnd.uniform(0, 20)]),
        curvature=rnd.random() < 0.8,
    )


@pytest.mark.parametrize("seed", range(40))
def test_random_polylines_sharp_corners_are_the_limit_of_rounded_ones(seed):
    # any shape: concave and convex corners, counter-slopes, flights, Coulomb and Voellmy
    kw = _random_case(seed)
    try:
        sharp = po.run(**kw)
    except ValueError:  # released from rest on a rise
        return
    if sharp["end"] in ("no release", "oscillating", "unbounded"):
        return
    e1 = po.run_rounded(r=0.01, **kw)["stop"]["x"] - sharp["stop"]["x"]
    e2 = po.run_rounded(r=0.005, **kw)["stop"]["x"] - sharp["stop"]["x"]
    assert abs(e2) < 0.05
    if sharp["events"][-1][0] != "v-notch rest":  # in a notch it settles somewhere on the arc
        assert abs(e2) <= abs(e1) + 1e-4
