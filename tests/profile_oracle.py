"""An independent oracle for a Coulomb block on a smooth ground line: SPEC §3.1's equations by scipy.

    ds/dt = v,   dv/dt = g sin β − sign(v) µ (g cos β + v² κ)

integrated by ``solve_ivp`` (DOP853, rtol 1e-12) on the product's fitted line (its ``geometry``,
``height``, ``position``: the same line, nothing else of the product), one leg per direction
(friction against that leg's direction, so that v crosses 0 smoothly at the stop event); at a stop
the block rests where |tan β| ≤ µ, else slides back. Lift-off where N/M = g cos β + v² κ falls to 0;
the flight is x'' = 0, z'' = −g until the path meets the ground (a root of the height gap by
brentq); at the landing the normal part of the velocity is lost, the tangential kept
(restitution 0 and 1). Past the last point the ground is horizontal: through that concave corner
v is multiplied by e^{−µΔβ}, then the flat run-out v²/(2µg). The largest speed is located as an
event (dv/dt = 0).
"""

import math

from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def _landing(ground, x0, z0, vx, vz, g):
    """The first time after take-off at which the parabola meets the ground again."""

    def gap(t):
        return z0 + vz * t - 0.5 * g * t * t - float(ground.height(x0 + vx * t))

    before, step = 1e-4, 1e-4
    while gap(before + step) >= 0.0:
        before, step = before + step, step * 1.05
    return brentq(gap, before, before + step, xtol=1e-15, rtol=1e-15)


def run(ground, s0, mu, v0=0.0, g=9.81, legs=200):
    """The motion from arc length ``s0`` at ``v0`` (+x): a dict of stop, reach, v_max, turns, flights, t_stop."""
    length = ground.length
    s, v, t = float(s0), float(v0), 0.0
    turns, flights, v_max = [], [], abs(v)
    x0 = float(ground.position(s)[0])
    reach = (x0, float(ground.position(s)[1]), 0.0)

    def note(x, z, when):
        nonlocal reach
        if x > reach[0]:
            reach = (x, z, when)

    for _ in range(legs):
        slope = float(ground.slope(s))
        if v == 0.0 and abs(math.tan(slope)) <= mu:
            x, z = (float(value) for value in ground.position(s))
            note(x, z, t)
            return {"stop": (x, z), "reach": reach, "v_max": v_max, "turns": turns, "flights": flights, "t_stop": t}
        direction = math.copysign(1.0, v or slope)

        def rhs(_, state, d=direction):
            slope, curvature = (float(value) for value in ground.geometry(state[0]))
            return [state[1], g * math.sin(slope) - d * mu * (g * math.cos(slope) + state[1] ** 2 * curvature)]

        def stop(_, state, d=direction):
            return d * state[1]

        def lift(_, state):
            slope, curvature = (float(value) for value in ground.geometry(state[0]))
            return g * math.cos(slope) + state[1] ** 2 * curvature

        def end(_, state, d=direction):
            return state[0] - (length if d > 0 else 0.0)

        def peak(time, state):
            return rhs(time, state)[1]

        stop.terminal, stop.direction = True, -1
        lift.terminal, lift.direction = True, -1
        end.terminal = True
        start = [s, v if v else direction * 1e-13]
        solution = solve_ivp(rhs, (t, t + 1e5), start, method="DOP853", rtol=1e-12, atol=1e-12,
                             events=(stop, lift, end, peak))  # fmt: skip
        for state in solution.y_events[3]:
            v_max = max(v_max, abs(state[1]))
        which = next(index for index in range(3) if solution.t_events[index].size)
        t = float(solution.t_events[which][0])
        s, v = (float(value) for value in solution.y_events[which][0])
        v_max = max(v_max, abs(v))
        x, z = (float(value) for value in ground.position(s))
        note(x, z, t)
        if which == 0:  # a stop: rest or a reversal
            v = 0.0
            if abs(math.tan(float(ground.slope(s)))) > mu:
                turns.append((x, z, t))
        elif which == 1:  # lift-off: a flight to the ground, the tangential part kept
            slope = float(ground.slope(s))
            vx, vz = v * math.cos(slope), -v * math.sin(slope)
            duration = _landing(ground, x, z, vx, vz, g)
            x_land = x + vx * duration
            z_land = float(ground.height(x_land))
            vz_land = vz - g * duration
            s = float(ground.arc_length_at_x(x_land))
            slope = float(ground.slope(s))
            flights.append({"takeoff": (x, z, abs(v), t), "landing": (x_land, z_land, math.hypot(vx, vz_land))})
            v_max = max(v_max, math.hypot(vx, vz_land))
            t += duration
            v = vx * math.cos(slope) - vz_land * math.sin(slope)
            note(x_land, z_land, t)
        else:  # the end of the survey: the concave corner onto the horizontal, then the flat
            if direction < 0 or float(ground.slope(s)) < 0.0:
                raise NotImplementedError("the oracle runs off the lower end only")
            v *= math.exp(-mu * float(ground.slope(s)))
            flat = v * v / (2.0 * mu * g)
            t += 2.0 * flat / v
            stop_point = (x + flat, z)
            note(*stop_point, t)
            return {"stop": stop_point, "reach": reach, "v_max": v_max, "turns": turns, "flights": flights, "t_stop": t}
    raise RuntimeError("more legs than allowed")
