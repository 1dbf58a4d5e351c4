"""Sparse field surveys, as a geologist brings them back: a point at each break of slope and a
few along each plane (heights to 0.1 m, so the planes along one face are not exactly
collinear: each small convex break is a tiny flight with curvature on). Plain data.

Each survey has exactly the keys of a case file: `points` [[x, z], ...] (becomes
track: {profile: {points: ...}}), `friction` ({mu} or {mu, xi, thickness}), `release`
({x, v0}), and optionally `restitution` ({normal, tangential}) and `curvature`. `as_case`
gives the YAML-ready dict.

TABLE (below) holds what tests/planes_oracle.py gives for each (sharp corners) and how far the
stop moves when every corner is rounded by a tangent arc of r = 1 m (planes_oracle.run_rounded,
solve_ivp on the smooth equations): tests/test_planes_oracle.py recomputes it.
"""

import copy

# fmt: off
SURVEYS = [
    {
        # a 70° cliff below a plateau, a 35° talus cone, an 8° debris fan, a level valley floor
        "name": "cliff onto talus onto fan",
        "points": [
            [0, 500], [20.0, 445.1], [40.0, 390.1], [60.0, 335.2], [110.0, 300.1], [160.0, 265.1],
            [210.0, 230.1], [260.0, 195.1], [310.0, 160.1], [410.0, 146.0], [510.0, 132.0],
            [610.0, 117.9], [710.0, 103.9], [810.0, 103.9], [910.0, 103.9],
        ],
        "friction": {"mu": 0.55},
        "release": {"x": 0.0, "v0": 0.0},
    },
    {
        # 38° slope, a 30 m bench (4°), 38° again, a 15° apron and a 2° run-out;
        # curvature off: a one-way Coulomb run, so H/L = mu exactly
        "name": "slope with a bench (curvature off)",
        "points": [
            [0, 300], [37.5, 270.7], [75.0, 241.4], [112.5, 212.1], [150.0, 182.8], [165.0, 181.8],
            [180.0, 180.7], [220.0, 149.5], [260.0, 118.2], [300.0, 87.0], [340.0, 76.2],
            [380.0, 65.5], [430.0, 63.8], [480.0, 62.0], [530.0, 60.3], [580.0, 58.5],
        ],
        "friction": {"mu": 0.45},
        "release": {"x": 10.0, "v0": 0.0},
        "curvature": False,
    },
    {
        # a 25° chute ending at a convex lip above a 55° wall, then a gentle (1.5°) run-out
        "name": "chute, lip and wall",
        "points": [
            [0, 400], [20.0, 390.7], [40.0, 381.3], [60.0, 372.0], [80.0, 362.7], [100.0, 353.4],
            [120.0, 344.0], [140.0, 334.7], [160.0, 325.4], [180.0, 316.1], [200.0, 306.7],
            [220.0, 278.2], [240.0, 249.6], [260.0, 221.0], [280.0, 192.5], [300.0, 163.9],
            [380.0, 161.8], [460.0, 159.7], [540.0, 157.6], [620.0, 155.5], [700.0, 153.4],
            [780.0, 151.4],
        ],
        "friction": {"mu": 0.25},
        "release": {"x": 0.0, "v0": 3.0},
    },
    {
        # five 12 m quarry faces at 70° with 6 m benches, then the quarry floor; the block
        # bounces from bench to bench (restitution normal 0.3)
        "name": "quarry benches",
        "points": [
            [0, 100], [4.4, 87.9], [10.4, 87.7], [14.8, 75.6], [20.8, 75.4], [25.2, 63.3],
            [31.2, 63.1], [35.6, 51.0], [41.6, 50.8], [46.0, 38.7], [52.0, 38.5], [72.0, 38.2],
            [92.0, 37.8], [112.0, 37.5],
        ],
        "friction": {"mu": 0.4},
        "release": {"x": 0.0, "v0": 0.0},
        "restitution": {"normal": 0.3, "tangential": 0.8},
    },
    {
        # a convex shoulder: 8°, 15°, 24°, 33°, 42°, 48°, then 30° and 12° below; released
        # on the 15° plane with 5 m/s, it flies off each convex break below and runs past
        # the end of the survey
        "name": "convex shoulder",
        "points": [
            [0, 600], [30.0, 595.8], [60.0, 591.6], [90.0, 583.5], [120.0, 575.5], [150.0, 562.1],
            [180.0, 548.8], [210.0, 529.3], [240.0, 509.8], [280.0, 473.8], [320.0, 437.8],
            [370.0, 382.2], [420.0, 326.7], [470.0, 297.9], [520.0, 269.0], [586.7, 254.8],
            [653.3, 240.6], [720.0, 226.5],
        ],
        "friction": {"mu": 0.4},
        "release": {"x": 125.0, "v0": 5.0},
    },
    {
        # a 40° valley side, a 2° floor and a 28° counter-slope (then 10°): the block climbs
        # the counter-slope, slides back and rests on the floor
        "name": "valley with a counter-slope",
        "points": [
            [0, 500], [60.0, 449.7], [120.0, 399.3], [180.0, 349.0], [240.0, 298.6],
            [300.0, 248.3], [350.0, 246.5], [400.0, 244.8], [450.0, 243.0], [500.0, 269.6],
            [550.0, 296.2], [600.0, 322.8], [650.0, 349.4], [725.0, 362.6], [800.0, 375.8],
        ],
        "friction": {"mu": 0.3},
        "release": {"x": 0.0, "v0": 0.0},
    },
    {
        # a rock avalanche path 2 km long: 35°, 25°, 12°, a 3° valley; Voellmy friction
        "name": "Voellmy rock avalanche",
        "points": [
            [0, 1500], [100.0, 1430.0], [200.0, 1360.0], [300.0, 1289.9], [400.0, 1219.9],
            [500.0, 1173.3], [600.0, 1126.7], [700.0, 1080.0], [800.0, 1033.4], [900.0, 986.8],
            [1000.0, 965.5], [1100.0, 944.3], [1200.0, 923.0], [1300.0, 901.7], [1400.0, 880.5],
            [1550.0, 872.6], [1700.0, 864.8], [1850.0, 856.9], [2000.0, 849.0],
        ],
        "friction": {"mu": 0.1, "xi": 500.0, "thickness": 5.0},
        "release": {"x": 0.0, "v0": 0.0},
    },
    {
        # a V-notch: 40° down into the notch, 35° up the far side, a level top; both sides
        # steeper than atan(mu) = 21.8°: the block swings, and rests in the notch
        "name": "V-notch",
        "points": [
            [0, 200], [37.5, 168.5], [75.0, 137.1], [112.5, 105.6], [150.0, 74.1], [183.3, 97.5],
            [216.7, 120.8], [250.0, 144.2], [300.0, 144.2],
        ],
        "friction": {"mu": 0.4},
        "release": {"x": 0.0, "v0": 0.0},
    },
]
# fmt: on

BY_NAME = {s["name"]: s for s in SURVEYS}


def as_case(survey):
    """The YAML-ready case dict of a survey: {name, track: {profile: {points}}, release,
    friction[, restitution][, curvature]}."""
    case = {
        "name": survey["name"],
        "track": {"profile": {"points": [list(map(float, p)) for p in survey["points"]]}},
        "release": dict(survey["release"]),
        "friction": dict(survey["friction"]),
    }
    if "restitution" in survey:
        case["restitution"] = dict(survey["restitution"])
    if "curvature" in survey:
        case["curvature"] = bool(survey["curvature"])
    return copy.deepcopy(case)


# What the oracle (tests/planes_oracle.py, sharp corners) gives, per survey name:
#   end, stop_x [m], reversals, flights: the landings with a normal speed above 0.5 m/s as
#   (takeoff x, landing x, landing v_normal) [m, m, m/s] (the tiny flights off the 0.1 m
#   rounding of the heights are left out; n_flights counts all), and
#   shift_r1: |stop(r = 1 m) - stop(sharp)| [m], the stop of the rounded-corner solve_ivp model
#   (run_rounded, r = 1 m) against the oracle's, with its own reversal count.
# fmt: off
TABLE = {
    "cliff onto talus onto fan": {
        "end": "rest", "stop_x": 462.6623, "reversals": 0, "n_flights": 1,
        "flights": [],
        "shift_r1": 0.0812, "reversals_r1": 0,
    },
    "slope with a bench (curvature off)": {
        "end": "rest", "stop_x": 524.9199, "reversals": 0, "n_flights": 0,
        "flights": [],
        "shift_r1": 0.0000, "reversals_r1": 0,
    },
    "chute, lip and wall": {
        "end": "rest", "stop_x": 492.2354, "reversals": 0, "n_flights": 4,
        "flights": [(200.0, 313.68, 53.73)],
        "shift_r1": 0.4462, "reversals_r1": 0,
    },
    "quarry benches": {
        "end": "rest", "stop_x": 56.2664, "reversals": 0, "n_flights": 8,
        "flights": [(10.4, 19.66, 15.31), (19.66, 30.79, 15.98), (30.79, 41.06, 16.04),
                    (41.06, 50.53, 16.04), (50.53, 54.56, 4.79), (54.56, 55.56, 1.44)],
        "shift_r1": 1.8103, "reversals_r1": 0,
    },
    "convex shoulder": {
        "end": "flat", "stop_x": 858.3720, "reversals": 0, "n_flights": 5,
        "flights": [(180.0, 182.58, 1.36), (240.0, 253.83, 3.06), (320.0, 350.33, 3.75)],
        "shift_r1": 0.0739, "reversals_r1": 0,
    },
    "valley with a counter-slope": {
        "end": "rest", "stop_x": 419.4447, "reversals": 1, "n_flights": 3,
        "flights": [],
        "shift_r1": 0.0592, "reversals_r1": 1,
    },
    "Voellmy rock avalanche": {
        "end": "rest", "stop_x": 1553.0972, "reversals": 0, "n_flights": 3,
        "flights": [],
        "shift_r1": 0.0010, "reversals_r1": 0,
    },
    "V-notch": {
        "end": "rest", "stop_x": 150.0000, "reversals": 4, "n_flights": 1,
        "flights": [],
        "shift_r1": 0.3743, "reversals_r1": 3,
    },
}
# fmt: on
