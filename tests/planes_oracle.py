"""An independent oracle for a sliding block on a ground of planes (a surveyed polyline).

Written from the rules alone, without the engine: numpy, scipy and math only. Two models:

- ``run``: the sharp-corner model. Closed forms on every plane (Coulomb and Voellmy),
  the corner rules (concave: v <- v exp(-mu dbeta) with curvature on; convex: a ballistic
  flight, each landing solved exactly plane by plane), reversals, the V-notch rest,
  the horizontal extensions beyond both ends, the foot, the reach.
- ``run_rounded``: the same polyline with every corner rounded by a tangent circular arc of
  radius r (capped so that the tangent length stays within ``cap`` of the shorter neighbouring
  plane), the smooth equations integrated by ``scipy.integrate.solve_ivp``:
  dv/dt = g sin(beta) - sign(v) [mu (g cos(beta) + v^2 kappa) + D], lift-off where the normal
  force g cos(beta) + v^2 kappa would turn negative, flights landing on the rounded ground.
  As r -> 0 it must converge to ``run`` (that is what the corner rules are the limit of).

Conventions: x horizontal, z up; the slope of a plane beta = atan(-dz/dx), positive where the
ground descends in +x; the block's direction d = +-1 is the sign of its x velocity and the slope
it sees is b = d beta. The planes are numbered 0..n for n survey points: plane 0 is the
horizontal extension before the first point, plane p (1..n-1) joins points p-1 and p,
plane n is the horizontal extension after the last point.
"""

import bisect
import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

G = 9.81
MAX_REVERSALS = 100  # after this many reversals: "oscillating"
MAX_BOUNCES = 50  # bounces at one landing (one chain of flights), then it slides
BOUNCE_MIN = 0.1  # m/s: e_n |v_n| above this bounces
VNOTCH_CLIMB = 0.01  # m: a climb shorter than this after a concave corner rests there
WIGGLE = 1.0  # m: the foot rule's wiggle height
CORNER_TOL = 1e-12  # rad: a change of slope below this is no corner (collinear points)

__all__ = ["run", "run_survey", "run_rounded", "run_rounded_survey", "Ground", "foot_index", "plane_advance", "Rounded"]


# ---------------------------------------------------------------------------------------
# the ground
# ---------------------------------------------------------------------------------------


class Ground:
    """The planes of a polyline with its two horizontal extensions."""

    def __init__(self, points):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
            raise ValueError("points must be [[x, z], ...] with at least 2 points")
        X = [float(v) for v in pts[:, 0]]
        Z = [float(v) for v in pts[:, 1]]
        if any(b <= a for a, b in zip(X, X[1:])):
            raise ValueError("x must be strictly increasing")
        self.X, self.Z = X, Z
        n = self.n = len(X)
        self.xl = [-math.inf] + X  # plane p spans [xl[p], xr[p]]
        self.xr = X + [math.inf]
        self.m = [0.0] + [(Z[p] - Z[p - 1]) / (X[p] - X[p - 1]) for p in range(1, n)] + [0.0]
        self.beta = [math.atan2(-(Z[p] - Z[p - 1]), X[p] - X[p - 1]) if 0 < p < n else 0.0 for p in range(n + 1)]
        self.sec = [math.sqrt(1.0 + mm * mm) for mm in self.m]  # ds/dx on each plane

    def plane_at(self, x, side=+1):
        """The plane containing x; at a survey point the one on its `side` (+1: +x side)."""
        return bisect.bisect_right(self.X, x) if side > 0 else bisect.bisect_left(self.X, x)

    def z_on(self, p, x):
        """The height of plane p's line at x (exact at its survey points)."""
        if p == 0:
            return self.Z[0]
        if p == self.n:
            return self.Z[-1]
        if x - self.X[p - 1] <= self.X[p] - x:
            return self.Z[p - 1] + self.m[p] * (x - self.X[p - 1])
        return self.Z[p] + self.m[p] * (x - self.X[p])

    def z_at(self, x):
        return self.z_on(self.plane_at(x, +1), x)


LEVEL_DEG = 0.1  # a plane no steeper than this is level for the foot
WIGGLE_REACH = 50.0  # m: a fall of WIGGLE farther downhill than this is no wiggle of the level point


def foot_index(X, Z, x_release):
    """The foot: the first survey point downhill of the release (x > x_release) whose +x plane
    is level (falls at no more than LEVEL_DEG; the last point's +x side is the flat extension)
    after a steeper plane, except a sub-metre wiggle: within WIGGLE_REACH downhill of the level
    point the ground falls more than 1 m below it before it has risen 1 m above it. None found:
    the last point."""
    n = len(X)
    level = math.tan(math.radians(LEVEL_DEG))
    for i in range(n):
        if not X[i] > x_release:
            continue
        if i < n - 1 and (Z[i] - Z[i + 1]) / (X[i + 1] - X[i]) > level:
            continue
        if 0 < i and (Z[i - 1] - Z[i]) / (X[i] - X[i - 1]) <= level:
            continue
        window = [Z[j] for j in range(i + 1, n) if X[j] <= X[i] + WIGGLE_REACH]
        if i < n - 1 and X[-1] > X[i] + WIGGLE_REACH:  # the ground where the window ends
            window.append(float(np.interp(X[i] + WIGGLE_REACH, X, Z)))
        counts = True
        for height in window:
            if height - Z[i] >= WIGGLE:
                break
            if Z[i] - height > WIGGLE:
                counts = False
                break
        if counts:
            return i
    return n - 1


# ---------------------------------------------------------------------------------------
# one plane: closed forms
# ---------------------------------------------------------------------------------------


def plane_advance(v0, b, s_len, mu, c, g=G):
    """Slide from speed v0 >= 0 on a plane of seen slope b (rad) for at most s_len (m, may be
    inf) with Coulomb friction mu and Voellmy drag c v^2 (c = g/(xi h); 0 for Coulomb).

    Returns ("stop", s, t) if v reaches 0 within s_len, ("end", v1, t) if it reaches the end
    with v1 > 0 (t the time taken), ("unbounded", None, None) if it never stops on an infinite
    plane."""
    a = g * (math.sin(b) - mu * math.cos(b))
    if c == 0.0:  # Coulomb: constant acceleration a
        if a < 0.0:
            s_stop = v0 * v0 / (-2.0 * a)
            if s_stop <= s_len:
                return ("stop", s_stop, (2.0 * s_stop / v0) if v0 > 0 else 0.0)
        if math.isinf(s_len):
            return ("unbounded", None, None)
        v1 = math.sqrt(max(v0 * v0 + 2.0 * a * s_len, 0.0))
        if v1 == 0.0:
            return ("stop", s_len, 2.0 * s_len / v0 if v0 > 0 else 0.0)
        return ("end", v1, 2.0 * s_len / (v0 + v1))
    # Voellmy: v^2(s) = a/c + (v0^2 - a/c) e^{-2cs}
    if a < 0.0:
        wp = math.sqrt(-a / c)
        s_stop = math.log1p(v0 * v0 * c / -a) / (2.0 * c)
        if s_stop <= s_len:
            return ("stop", s_stop, math.atan(v0 / wp) / (c * wp))
        v1sq = v0 * v0 * math.exp(-2.0 * c * s_len) - (a / c) * math.expm1(-2.0 * c * s_len)
        v1 = math.sqrt(max(v1sq, 0.0))
        if v1 == 0.0:
            return ("stop", s_len, math.atan(v0 / wp) / (c * wp))
        t = math.atan((v0 - v1) * wp / (wp * wp + v0 * v1)) / (c * wp)
        return ("end", v1, t)
    if math.isinf(s_len):
        return ("unbounded", None, None)
    w = math.sqrt(a / c)
    if w == 0.0:  # a == 0 (or below what a square root resolves): v = v0 e^{-cs}
        v1 = v0 * math.exp(-c * s_len)
        return ("end", v1, math.expm1(c * s_len) / (c * v0))
    v1 = math.sqrt(v0 * v0 * math.exp(-2.0 * c * s_len) - (a / c) * math.expm1(-2.0 * c * s_len))
    y0, y1 = v0 / w, v1 / w
    if y1 >= 2.0 and y0 > y1:
        # decelerating far above the terminal speed: acoth(y1) - acoth(y0)
        # = atanh(w (v0 - v1) / (v0 v1 - w^2)), well conditioned (and no overflow for tiny w)
        t = math.atanh(w * (v0 - v1) / (v0 * v1 - w * w)) / (c * w)
    else:
        # atanh(y1) - atanh(y0) (or the acoth pair) = cs + ln((1 + y1)/(1 + y0))
        t = (c * s_len + math.log((1.0 + y1) / (1.0 + y0))) / (c * w)
    return ("end", v1, t)


# ---------------------------------------------------------------------------------------
# the sharp-corner model
# ---------------------------------------------------------------------------------------


def _restitution(restitution):
    if restitution is None:
        return 0.0, 1.0
    if isinstance(restitution, dict):
        return float(restitution.get("normal", 0.0)), float(restitution.get("tangential", 1.0))
    en, et = restitution
    return float(en), float(et)


def _drag(mu, xi, thickness, g):
    if xi is None and thickness is None:
        return 0.0
    if xi is None or thickness is None:
        raise ValueError("Voellmy needs both xi and thickness")
    return g / (float(xi) * float(thickness))


class _Run:
    def __init__(self, ground, mu, c, g, x_r, z_r, foot_i):
        self.gr, self.mu, self.c, self.g = ground, mu, c, g
        self.x_r, self.z_r = x_r, z_r
        self.foot_i = foot_i
        self.foot_x = ground.X[foot_i]
        self.v_foot = None
        self.t_foot = None
        self.turns, self.flights, self.events = [], [], []
        self.reversals = 0
        self.reach = {"x": x_r, "z": z_r, "t": 0.0}
        self.v_max = 0.0
        self.v_max_ground = 0.0

    def at(self, x, z, t):
        if x > self.reach["x"]:
            self.reach = {"x": x, "z": z, "t": t}

    def speed(self, v, ground=True):
        self.v_max = max(self.v_max, v)
        if ground:
            self.v_max_ground = max(self.v_max_ground, v)

    def foot(self, v, t):
        if self.v_foot is None:
            self.v_foot, self.t_foot = v, t


def _fly(gr, g, x0, z0, vx, vz, p_start):
    """The first meeting of the path x0 + vx t, z0 + vz t - g t^2/2 (starting on plane
    p_start) with the ground. Returns (t, plane, x, z): walks the planes in the direction of
    vx; on each, h(tau) = h_e + c1 tau - g tau^2/2 is the height above the plane's line from
    the entry, and (h concave) the landing is its larger root."""
    sx = (vx > 0) - (vx < 0)
    p = p_start
    te, he = 0.0, 0.0  # entry time, height above the plane's line there
    while True:
        vze = vz - g * te
        c1 = vze - gr.m[p] * vx
        disc = c1 * c1 + 2.0 * g * he
        if disc < 0.0:
            tau = 0.0
        else:
            sq = math.sqrt(disc)
            tau = (c1 + sq) / g if c1 >= 0.0 else (2.0 * he / (sq - c1) if sq - c1 > 0 else 0.0)
            tau = max(tau, 0.0)
        if sx > 0:
            xb = gr.xr[p]
        elif sx < 0:
            xb = gr.xl[p]
        else:
            xb = None
        tb = math.inf if xb is None or math.isinf(xb) else (xb - x0) / vx
        tl = te + tau
        if tl <= tb:
            xl = x0 + vx * tl
            if sx > 0:
                xl = min(xl, gr.xr[p])
            elif sx < 0:
                xl = max(xl, gr.xl[p])
            return tl, p, xl, gr.z_on(p, xl)
        # into the next plane at its survey point xb
        i = p if sx > 0 else p - 1
        te = tb
        he = z0 + vz * tb - 0.5 * g * tb * tb - gr.Z[i]
        p += sx


def _flight_chain(st, x0, z0, vx, vz, p0, t0, en, et):
    """Flights from (x0, z0) on plane p0 at time t0 until the block slides. Returns
    (plane, x, d, v, t) of the slide (v may be 0)."""
    gr, g = st.gr, st.g
    bounces = 0
    while True:
        v_take = math.hypot(vx, vz)
        st.speed(v_take, ground=False)
        tf, pl, xl, zl = _fly(gr, g, x0, z0, vx, vz, p0)
        Vx, Vz = vx, vz - g * tf
        t_land = t0 + tf
        if st.v_foot is None and vx > 0 and x0 < st.foot_x <= xl:
            tfo = (st.foot_x - x0) / vx
            st.foot(math.hypot(vx, vz - g * tfo), t0 + tfo)
        bl = gr.beta[pl]
        tx, tz = math.cos(bl), -math.sin(bl)
        nx, nz = math.sin(bl), math.cos(bl)
        v_t = Vx * tx + Vz * tz
        v_n = Vx * nx + Vz * nz
        v_in = math.hypot(Vx, Vz)
        st.speed(v_in, ground=False)
        bounce = en * abs(v_n) > BOUNCE_MIN and bounces < MAX_BOUNCES
        if bounce:
            bvx = et * v_t * tx + en * abs(v_n) * nx
            bvz = et * v_t * tz + en * abs(v_n) * nz
            v_out = math.hypot(bvx, bvz)
        else:
            v_out = et * abs(v_t)
        st.flights.append(
            {
                "takeoff": {"x": x0, "z": z0, "v": v_take, "t": t0},
                "landing": {
                    "x": xl,
                    "z": zl,
                    "v_in": v_in,
                    "v_normal": abs(v_n),
                    "v_out": v_out,
                    "t": t_land,
                    "plane": pl,
                    "bounce": bounce,
                },
            }
        )
        st.at(xl, zl, t_land)
        if bounce:
            bounces += 1
            x0, z0, vx, vz, p0, t0 = xl, zl, bvx, bvz, pl, t_land
            continue
        d = 1 if v_t > 0 else -1
        st.speed(v_out)
        return pl, xl, d, v_out, t_land


def _result(st, end, stop, t_stop, g, mu, c, extra=None):
    out = {
        "end": end,
        "stop": None if stop is None else {"x": stop[0], "z": stop[1]},
        "L": None if stop is None else stop[0] - st.x_r,
        "H": None if stop is None else st.z_r - stop[1],
        "t_stop": t_stop,
        "reversals": st.reversals,
        "turns": st.turns,
        "flights": st.flights,
        "reach": st.reach,
        "v_max": st.v_max,
        "v_max_ground": st.v_max_ground,
        "foot_x": st.foot_x,
        "v_foot": st.v_foot,
        "t_foot": st.t_foot,
        "release": {"x": st.x_r, "z": st.z_r},
        "events": st.events,
    }
    if end == "unbounded":
        out["reach"] = None
    if extra:
        out.update(extra)
    return out


def run(points, mu, xi=None, thickness=None, release_x=None, v0=0.0, restitution=(0.0, 1.0), curvature=True, g=G):
    """The sharp-corner model. Returns a dict: end ("rest" | "flat" | "oscillating" |
    "unbounded" | "no release"), stop {x, z} or None, L = x_stop - x_release,
    H = z_release - z_stop, t_stop, reversals, turns [{x, z, t}], flights
    [{takeoff: {x, z, v, t}, landing: {x, z, v_in, v_normal, v_out, t, plane, bounce}}],
    reach {x, z, t} (None if unbounded), v_max (flights included), v_max_ground (sliding
    only), foot_x, v_foot (None if the foot is never reached), t_foot, release {x, z},
    events (the corners, stops and turns, for reading)."""
    gr = Ground(points)
    mu = float(mu)
    c = _drag(mu, xi, thickness, g)
    en, et = _restitution(restitution)
    v0 = float(v0)
    if v0 < 0:
        raise ValueError("v0 must be >= 0")
    x_r = gr.X[0] if release_x is None else float(release_x)
    p = gr.plane_at(x_r, +1)
    z_r = gr.z_on(p, x_r)
    st = _Run(gr, mu, c, g, x_r, z_r, foot_index(gr.X, gr.Z, x_r))
    beta = gr.beta[p]
    if v0 == 0.0 and not abs(math.tan(beta)) > mu:
        return _result(st, "no release", (x_r, z_r), 0.0, g, mu, c)
    if v0 == 0.0 and beta < 0.0:
        raise ValueError("released from rest where the ground rises in +x")
    d, v, x, t = 1, v0, x_r, 0.0
    st.speed(v)
    n = gr.n
    while True:
        b = d * gr.beta[p]
        x_end = gr.xr[p] if d > 0 else gr.xl[p]
        s_len = math.inf if math.isinf(x_end) else abs(x_end - x) * gr.sec[p]
        kind, val, dt = plane_advance(v, b, s_len, mu, c, g)
        if kind == "unbounded":
            return _result(st, "unbounded", None, None, g, mu, c)
        if kind == "stop":
            t += dt
            xs = x + d * val / gr.sec[p]
            xs = min(xs, x_end) if d > 0 else max(xs, x_end)
            zs = gr.z_on(p, xs)
            st.at(xs, zs, t)
            if abs(math.tan(gr.beta[p])) <= mu:
                st.events.append(("rest", xs, zs, t))
                end = "flat" if p in (0, n) else "rest"
                return _result(st, end, (xs, zs), t, g, mu, c)
            st.reversals += 1
            st.turns.append({"x": xs, "z": zs, "t": t})
            st.events.append(("turn", xs, zs, t))
            if st.reversals >= MAX_REVERSALS:
                return _result(st, "oscillating", None, None, g, mu, c)
            d, v, x = -d, 0.0, xs
            continue
        # at the corner
        v, t, x = val, t + dt, x_end
        i = p if d > 0 else p - 1  # the survey point
        zc = gr.Z[i]
        st.at(x, zc, t)
        st.speed(v)
        q = p + d
        b1, b2 = d * gr.beta[p], d * gr.beta[q]
        if b2 < b1 - CORNER_TOL:  # concave
            v_in = v
            if curvature:
                v *= math.exp(-mu * (b1 - b2))
            st.events.append(("concave", x, zc, t, v_in, v))
            if d > 0 and i == st.foot_i:
                st.foot(v, t)
            if b1 > 0.0 > b2 and abs(math.tan(b2)) > mu:  # a V-notch: down into it, up out of it
                e = v * v / (2.0 * g * (math.sin(-b2) + mu * math.cos(b2)))
                if e < VNOTCH_CLIMB:
                    st.events.append(("v-notch rest", x, zc, t))
                    return _result(st, "rest", (x, zc), t, g, mu, c)
            p = q
            continue
        if b2 > b1 + CORNER_TOL and curvature:  # convex: take off
            st.events.append(("takeoff", x, zc, t, v))
            if d > 0 and i == st.foot_i:
                st.foot(v, t)
            vx, vz = d * v * math.cos(b1), -v * math.sin(b1)
            p, x, d, v, t = _flight_chain(st, x, zc, vx, vz, q, t, en, et)
            if v == 0.0:
                bl = gr.beta[p]
                zs = gr.z_on(p, x)
                if abs(math.tan(bl)) <= mu:
                    end = "flat" if p in (0, n) else "rest"
                    return _result(st, end, (x, zs), t, g, mu, c)
                d = 1 if bl > 0 else -1
            continue
        st.events.append(("corner", x, zc, t, v))  # followed, v unchanged
        if d > 0 and i == st.foot_i:
            st.foot(v, t)
        p = q


def _survey_kwargs(survey):
    fr = survey["friction"]
    rel = survey.get("release", {})
    res = survey.get("restitution")
    return dict(
        points=survey["points"],
        mu=fr["mu"],
        xi=fr.get("xi"),
        thickness=fr.get("thickness"),
        release_x=rel.get("x"),
        v0=rel.get("v0", 0.0),
        restitution=(0.0, 1.0) if res is None else (res.get("normal", 0.0), res.get("tangential", 1.0)),
        curvature=survey.get("curvature", True),
        g=survey.get("gravity", G),
    )


def run_survey(survey, points=None):
    """run() on a survey dict of tests/sparse_surveys.py (on ``points`` instead of its own, if given)."""
    kwargs = _survey_kwargs(survey)
    return run(**{**kwargs, "points": kwargs["points"] if points is None else points})


# ---------------------------------------------------------------------------------------
# the rounded model: tangent arcs at the corners, solve_ivp on the smooth equations
# ---------------------------------------------------------------------------------------


class _Piece:
    __slots__ = ("kind", "S0", "S1", "x0", "z0", "th", "cx", "cz", "r", "sgn", "xa", "xb", "sharp_end")

    def pos(self, S):
        if self.kind == "line":
            return (self.x0 + (S - self.S0) * math.cos(self.th), self.z0 + (S - self.S0) * math.sin(self.th))
        th = self.theta(S)
        return (self.cx + self.sgn * self.r * math.sin(th), self.cz - self.sgn * self.r * math.cos(th))

    def theta(self, S):
        if self.kind == "line":
            return self.th
        return self.th + self.sgn * (S - self.S0) / self.r

    def kappa(self):
        return 0.0 if self.kind == "line" else self.sgn / self.r

    def z_of_x(self, x):
        if self.kind == "line":
            return self.z0 + (x - self.x0) * math.tan(self.th)
        dx = x - self.cx
        return self.cz - self.sgn * math.sqrt(max(self.r * self.r - dx * dx, 0.0))

    def S_of_x(self, x):
        if self.kind == "line":
            return self.S0 + (x - self.x0) / math.cos(self.th)
        s = max(-1.0, min(1.0, (x - self.cx) / (self.sgn * self.r)))
        th = math.asin(s)
        return self.S0 + (th - self.th) * self.r * self.sgn


class Rounded:
    """The polyline with each corner (the two end corners too) rounded by a tangent circular
    arc of radius r, the tangent length r tan(|dtheta|/2) capped at cap x the shorter
    neighbouring plane. Corners listed in `sharp` (survey point indices) are left sharp."""

    BIG = 1e7

    def __init__(self, points, r, cap=0.4, sharp=()):
        gr = self.gr = Ground(points)
        X, Z, n = gr.X, gr.Z, gr.n
        th = [-b for b in gr.beta]  # direction angle of each plane
        length = [math.inf] + [math.hypot(X[p] - X[p - 1], Z[p] - Z[p - 1]) for p in range(1, n)] + [math.inf]
        ell, rad = [0.0] * n, [0.0] * n
        for i in range(n):  # corner i: plane i -> plane i+1
            dth = th[i + 1] - th[i]
            if abs(dth) < CORNER_TOL or i in sharp or r <= 0:
                continue
            tn = math.tan(abs(dth) / 2.0)
            ell[i] = min(r * tn, cap * min(length[i], length[i + 1]))
            rad[i] = ell[i] / tn
        self.ell, self.rad = ell, rad
        pieces = []
        S = -self.BIG
        # plane 0 from far left to the first tangent point
        for p in range(n + 1):
            if p == 0:
                xa, za = X[0] - self.BIG, Z[0]
            else:
                i = p - 1
                xa = X[i] + ell[i] * math.cos(th[p])
                za = Z[i] + ell[i] * math.sin(th[p])
            if p == n:
                xb, zb = X[-1] + self.BIG, Z[-1]
            else:
                xb = X[p] - ell[p] * math.cos(th[p])
                zb = Z[p] - ell[p] * math.sin(th[p])
            pc = _Piece()
            pc.kind, pc.S0, pc.x0, pc.z0, pc.th = "line", S, xa, za, th[p]
            pc.S1 = S + math.hypot(xb - xa, zb - za)
            pc.xa, pc.xb = xa, xb
            pc.sharp_end = False
            pieces.append(pc)
            S = pc.S1
            if p == n:
                break
            if ell[p] > 0.0:  # the arc at corner p
                dth = th[p + 1] - th[p]
                ac = _Piece()
                ac.kind, ac.S0, ac.th, ac.r = "arc", S, th[p], rad[p]
                ac.sgn = 1 if dth > 0 else -1
                nx, nz = -math.sin(th[p]), math.cos(th[p])  # left normal of plane p
                ac.cx, ac.cz = xb + ac.sgn * rad[p] * nx, zb + ac.sgn * rad[p] * nz
                ac.S1 = S + rad[p] * abs(dth)
                ac.xa = xb
                ac.xb = ac.cx + ac.sgn * rad[p] * math.sin(th[p + 1])
                ac.sharp_end = False
                pieces.append(ac)
                S = ac.S1
            elif abs(th[p + 1] - th[p]) >= CORNER_TOL:
                pc.sharp_end = True
        self.pieces = pieces
        self.xa = [pc.xa for pc in pieces]

    def piece_at(self, x, side=+1):
        k = (bisect.bisect_right(self.xa, x) if side > 0 else bisect.bisect_left(self.xa, x)) - 1
        return max(0, min(k, len(self.pieces) - 1))


def _rounded_liftoff_possible(pc, curvature):
    return curvature and pc.kind == "arc" and pc.sgn < 0


def _rounded_fly(rd, g, x0, z0, vx, vz, k0):
    """First meeting of the ballistic path with the rounded ground, from piece k0.
    Returns (t, piece, x)."""
    sx = (vx > 0) - (vx < 0)
    k = k0
    pcs = rd.pieces

    def h(t, pc):
        x = x0 + vx * t
        return z0 + vz * t - 0.5 * g * t * t - pc.z_of_x(x)

    te = 0.0
    first = True
    while True:
        pc = pcs[k]
        if sx > 0:
            tb = (pc.xb - x0) / vx
        elif sx < 0:
            tb = (pc.xa - x0) / vx
        else:
            tb = math.inf
        if pc.kind == "line":
            m = math.tan(pc.th)
            he = 0.0 if first else h(te, pc)
            c1 = (vz - g * te) - m * vx
            disc = c1 * c1 + 2.0 * g * he
            if disc < 0:
                tau = 0.0
            else:
                sq = math.sqrt(disc)
                tau = (c1 + sq) / g if c1 >= 0 else (2 * he / (sq - c1) if sq - c1 > 0 else 0.0)
            tl = te + max(tau, 0.0)
            if tl <= tb:
                return tl, k, x0 + vx * tl
        else:
            tb_eff = tb if math.isfinite(tb) else te + 100.0
            ts = np.linspace(te, tb_eff, 257)
            hs = np.array([h(t, pc) for t in ts])
            thresh = -1e-9 if first else 0.0
            below = np.nonzero(hs[1:] < thresh)[0]
            if len(below):
                j = below[0] + 1
                lo = ts[j - 1]
                if hs[j - 1] < 0:  # grazing start: land at the start
                    return lo, k, x0 + vx * lo
                tl = brentq(lambda t, pc=pc: h(t, pc), lo, ts[j], xtol=1e-14, rtol=1e-15)
                return tl, k, x0 + vx * tl
        te = tb
        first = False
        k += sx


def run_rounded(
    points,
    mu,
    r,
    xi=None,
    thickness=None,
    release_x=None,
    v0=0.0,
    restitution=(0.0, 1.0),
    curvature=True,
    g=G,
    cap=0.4,
    rtol=1e-11,
    max_steps=100000,
):
    """The rounded model (see the module docstring). A release at a survey point keeps that
    corner sharp (the block starts on its +x plane, as in ``run``); reaching it again raises.
    Returns a dict like ``run``'s: end, stop, L, H, t_stop, reversals, turns, flights, reach,
    v_max, plus liftoffs (the x where each flight left the ground and the piece: 'arc' or
    'line')."""
    c = _drag(mu, xi, thickness, g)
    en, et = _restitution(restitution)
    gr0 = Ground(points)
    x_r = gr0.X[0] if release_x is None else float(release_x)
    sharp = tuple(i for i, xx in enumerate(gr0.X) if xx == x_r)
    rd = Rounded(points, r, cap=cap, sharp=sharp)
    pcs = rd.pieces
    k = rd.piece_at(x_r, +1)
    S = pcs[k].S_of_x(x_r)
    z_r = pcs[k].pos(S)[1]
    turns, flights, liftoffs = [], [], []
    reach = {"x": x_r, "z": z_r, "t": 0.0}
    state = {"vmax": float(v0)}

    def out(end, stop, t_stop):
        return {
            "end": end,
            "stop": None if stop is None else {"x": stop[0], "z": stop[1]},
            "L": None if stop is None else stop[0] - x_r,
            "H": None if stop is None else z_r - stop[1],
            "t_stop": t_stop,
            "reversals": len(turns),
            "turns": turns,
            "flights": flights,
            "liftoffs": liftoffs,
            "reach": reach,
            "v_max": state["vmax"],
            "release": {"x": x_r, "z": z_r},
            "rounded": rd,
        }

    beta_r = -pcs[k].theta(S)
    if v0 == 0 and not abs(math.tan(beta_r)) > mu:
        return out("no release", (x_r, z_r), 0.0)
    if v0 == 0 and beta_r < 0:
        raise ValueError("released from rest where the ground rises in +x")
    d, u, t = 1, float(v0), 0.0

    def note(x, z, tt):
        nonlocal reach
        if x > reach["x"]:
            reach = {"x": x, "z": z, "t": tt}

    for _ in range(max_steps):
        pc = pcs[k]
        kap = pc.kappa() if curvature else 0.0
        lift = _rounded_liftoff_possible(pc, curvature)

        def rhs(_t, y, pc=pc, kap=kap, d=d):
            th = pc.theta(y[0])
            sb, cb = -math.sin(th), math.cos(th)  # sin beta, cos beta
            N = g * cb + y[1] * y[1] * kap
            return [y[1], g * sb - d * (mu * N + c * y[1] * y[1])]

        def ev_end(_t, y, pc=pc, d=d):
            return y[0] - (pc.S1 if d > 0 else pc.S0)

        ev_end.terminal, ev_end.direction = True, d

        def ev_stop(_t, y, d=d):
            return d * y[1]

        ev_stop.terminal, ev_stop.direction = True, -1

        def ev_lift(_t, y, pc=pc, kap=kap):
            return g * math.cos(pc.theta(y[0])) + y[1] * y[1] * kap

        ev_lift.terminal, ev_lift.direction = True, -1

        events = [ev_end, ev_stop] + ([ev_lift] if lift else [])
        kind = None
        if lift and ev_lift(t, [S, u]) < 0:
            kind = "lift"
        elif (d > 0 and S >= pc.S1) or (d < 0 and S <= pc.S0):
            kind = "end"
        else:
            t_start = t
            sol = solve_ivp(
                rhs,
                (t, t + 1e6),
                [S, u],
                method="DOP853",
                rtol=rtol,
                atol=[1e-10, 1e-12],
                events=events,
                dense_output=True,
            )
            if sol.status != 1:
                raise RuntimeError(f"solve_ivp: {sol.message}")
            which = [j for j, te in enumerate(sol.t_events) if len(te)]
            j = which[0]
            t = float(sol.t_events[j][0])
            S, u = (float(v) for v in sol.y_events[j][0])
            kind = ["end", "stop", "lift"][j]
            bound = pc.S1 if d > 0 else pc.S0
            if kind != "end" and d * (S - bound) > 0:
                # the end was passed inside a step that came back (the equations beyond
                # u = 0 are not the block's): S is monotone up to the event, find the crossing
                t = brentq(lambda tt, sol=sol, bound=bound: sol.sol(tt)[0] - bound, t_start, t, xtol=1e-14, rtol=1e-15)
                S, u = bound, float(sol.sol(t)[1])
                kind = "end"
        state["vmax"] = max(state["vmax"], abs(u))
        x, z = pc.pos(S)
        note(x, z, t)
        if kind == "end":
            if d > 0:
                S = pc.S1
                if pc.sharp_end:
                    raise RuntimeError("the block came back to the sharp release corner")
                k += 1
            else:
                S = pc.S0
                if k > 0 and pcs[k - 1].sharp_end:
                    raise RuntimeError("the block came back to the sharp release corner")
                k -= 1
            continue
        if kind == "stop":
            u = 0.0
            bs = -pc.theta(S)
            if abs(math.tan(bs)) <= mu:
                end = "flat" if (k == 0 or k == len(pcs) - 1) else "rest"
                return out(end, (x, z), t)
            turns.append({"x": x, "z": z, "t": t})
            if len(turns) >= MAX_REVERSALS:
                return out("oscillating", None, None)
            d = 1 if bs > 0 else -1
            continue
        # lift-off: flights until it slides
        th = pc.theta(S)
        vx, vz = u * math.cos(th), u * math.sin(th)
        liftoffs.append({"x": x, "z": z, "t": t, "v": abs(u), "piece": pc.kind, "k": k, "arc_x": (pc.xa, pc.xb)})
        bounces = 0
        x0, z0, k0 = x, z, k
        while True:
            tf, kl, xl = _rounded_fly(rd, g, x0, z0, vx, vz, k0)
            pl = pcs[kl]
            Sl = pl.S_of_x(xl)
            xl, zl = pl.pos(Sl)
            Vx, Vz = vx, vz - g * tf
            thl = pl.theta(Sl)
            tx, tz = math.cos(thl), math.sin(thl)
            nx, nz = -math.sin(thl), math.cos(thl)
            v_t, v_n = Vx * tx + Vz * tz, Vx * nx + Vz * nz
            v_in = math.hypot(Vx, Vz)
            state["vmax"] = max(state["vmax"], v_in)
            bounce = en * abs(v_n) > BOUNCE_MIN and bounces < MAX_BOUNCES
            if bounce:
                bvx = et * v_t * tx + en * abs(v_n) * nx
                bvz = et * v_t * tz + en * abs(v_n) * nz
                v_out = math.hypot(bvx, bvz)
            else:
                v_out = et * abs(v_t)
            flights.append(
                {
                    "takeoff": {"x": x0, "z": z0, "v": math.hypot(vx, vz), "t": t},
                    "landing": {"x": xl, "z": zl, "v_in": v_in, "v_normal": abs(v_n), "v_out": v_out, "t": t + tf},
                }
            )
            t += tf
            note(xl, zl, t)
            if bounce:
                bounces += 1
                x0, z0, vx, vz, k0 = xl, zl, bvx, bvz, kl
                continue
            k, S = kl, Sl
            u = et * v_t
            break
        if u == 0.0:
            bs = -pcs[k].theta(S)
            if abs(math.tan(bs)) <= mu:
                return out("rest", (xl, zl), t)
            d = 1 if bs > 0 else -1
        else:
            d = 1 if u > 0 else -1
    raise RuntimeError("too many steps")


def run_rounded_survey(survey, r, **kw):
    """run_rounded() on a survey dict of tests/sparse_surveys.py."""
    kwargs = _survey_kwargs(survey)
    return run_rounded(r=r, **kwargs, **kw)
