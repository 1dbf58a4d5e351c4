"""--method exact on a profile gives a lane the same results, to the last bit, whatever runs it (issue 22):
alone, or in a lockstep batch with other lanes (other µ, other release points, the curvature term
off) before and after it: a sweep split among workers, or cases run together, must not move a bit.
"""

from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sparse_surveys import BY_NAME, as_case

import runout

CASES = Path(__file__).resolve().parent.parent / "cases"


def plane_into_a_curve():
    """A 30° plane, a parabola tangent to it and to the level floor, the floor: a smooth reading."""
    x = np.arange(0.0, 801.0, 2.0)
    floor, bend = 57.735027, 9.6225e-4 * (400.0 - np.clip(x, 100.0, 400.0)) ** 2
    z = floor + bend + np.tan(np.radians(30.0)) * np.maximum(100.0 - x, 0.0)
    return {"name": "plane into a curve", "track": {"profile": {"points": np.column_stack((x, z)).tolist()}},
            "release": {"x": 0.0}, "friction": {"mu": 0.25}}  # fmt: skip


def counter_slope():
    """The bundled surveyed slope with a counter-slope (a smooth reading of a noisy survey)."""
    (case,) = runout.read_cases(str(CASES / "profile-counter-slope.yaml"))
    return {**case.mapping, "track": {"profile": {"csv": str(CASES / "profile-counter-slope.csv")}}}


#: Each ground: its case, the range of µ drawn and the range of release x [m] of the other lanes.
GROUNDS = {
    "plane into a curve": (plane_into_a_curve(), (0.05, 0.5), (0.0, 90.0)),
    "counter-slope": (counter_slope(), (0.2, 0.6), (0.0, 300.0)),
    "planes": (as_case(BY_NAME["valley with a counter-slope"]), (0.2, 0.6), (0.0, 250.0)),
}


def lane(ground, mu, release_x=None, curvature=True):
    """The case of ``ground`` with friction ``mu``, released at ``release_x`` (None: the case's own release)."""
    document, _, _ = GROUNDS[ground]
    release = document["release"] if release_x is None else {"x": release_x}
    return runout.case_from_dict({**document, "friction": {"mu": mu}, "release": release, "curvature": curvature})


def record(result):
    """Everything of a result: the contract's record, and the turning points and flights of its run."""
    return result.to_dict(), result.run.turns, result.run.flights


@st.composite
def batches(draw):
    """A ground, the µ of a lane on it, and other lanes on it (µ, release x, curvature) to run before and after it."""
    ground = draw(st.sampled_from(sorted(GROUNDS)))
    _, (low, high), releases = GROUNDS[ground]
    mus = st.floats(low, high)
    release = st.one_of(st.none(), st.floats(*releases))
    others = st.tuples(mus, release, st.booleans())
    return ground, draw(mus), draw(st.lists(others, max_size=4)), draw(st.lists(others, min_size=1, max_size=4))


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(batches())
def test_a_lane_alone_and_in_a_batch_is_the_same_to_the_bit(batch):
    ground, mu, before, after = batch
    target = lane(ground, mu)
    (alone,) = runout.simulate([target], method="exact")
    others = [lane(ground, *other) for other in (*before, *after)]
    together = runout.simulate([*others[: len(before)], target, *others[len(before) :]], method="exact")
    assert record(together[len(before)]) == record(alone)


def test_a_sweep_of_mu_is_the_same_in_one_batch_and_in_two():
    """``sweep-mu --workers 2`` runs chunks of 500 lanes where one process runs 1000 in one batch."""
    case = lane("plane into a curve", 0.25)
    mus = np.linspace(0.05, 0.5, 1000)
    whole = runout.sweep_mu(case, mus, method="exact")
    halves = [*runout.sweep_mu(case, mus[:500], method="exact"), *runout.sweep_mu(case, mus[500:], method="exact")]
    assert [record(result) for result in halves] == [record(result) for result in whole]
