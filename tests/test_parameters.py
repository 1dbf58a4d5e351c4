"""Typed parameter paths (runout.parameters): the same cases and errors as editing the document."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

import runout
from runout.cases import CaseError, with_values
from runout.parameters import PATHS, cases_at

CASES = Path(__file__).resolve().parent.parent / "cases"


def as_edited(case, values):
    """The case at each row of ``values`` through the document, an error in place of a refused row."""
    count = len(next(iter(values.values())))
    rows = []
    for row in range(count):
        try:
            rows.append(with_values(case, {key: float(column[row]) for key, column in values.items()}))
        except CaseError as error:
            rows.append(error)
    return rows


def assert_same(case, values):
    for fast, edited in zip(cases_at(case, values), as_edited(case, values), strict=True):
        if isinstance(edited, CaseError):
            assert isinstance(fast, CaseError) and (fast.key, str(fast)) == (edited.key, str(edited))
            continue
        assert fast == edited and fast.mapping == edited.mapping
        assert (fast.release_slope_deg, fast.warnings, fast.uncertain) == (
            edited.release_slope_deg,
            edited.warnings,
            edited.uncertain,
        )
        track, other = fast.problem.track, edited.problem.track
        for name in ("release_slope", "release_radius_of_curvature", "length", "length_scale"):
            if hasattr(other, name):
                assert getattr(track, name) == getattr(other, name)


def uncertain_spiral():
    case = runout.read_cases(str(CASES / "uncertain-spiral.yaml"))[0]
    plain = {key: value for key, value in case.mapping.items() if key != "uncertain"}
    return dataclasses.replace(case, mapping=plain, uncertain=())


def test_friction_and_release_slope_on_a_spiral_as_the_document_gives_them():
    rng = np.random.default_rng(0)
    values = {"friction.mu": rng.normal(0.3, 0.3, 200), "release.slope_deg": rng.uniform(-10.0, 100.0, 200)}
    assert_same(uncertain_spiral(), values)


def test_refused_values_give_the_case_files_errors_first_key_first():
    case = uncertain_spiral()
    speeds = [0.0, 1.0, -1.0, math.nan, 1e9, 5.0]
    assert_same(case, {"release.v0": speeds, "friction.phi_deg": [10.0, 95.0, -1.0, 30.0, 20.0, math.inf]})
    errors = cases_at(case, {"friction.phi_deg": [95.0], "release.v0": [-1.0]})
    assert errors[0].key == "release.v0"  # the release is read before the friction


def test_voellmy_on_a_plane_and_a_circle_released_by_slope():
    plane = runout.case_from_dict(
        {"track": {"plane": {"slope_deg": 30, "height": 100}}, "friction": {"mu": 0.2, "xi": 500, "thickness": 2}}
    )
    values = {"friction.xi": [1.0, 0.0, -1.0, 1e3], "friction.thickness": [1.0, 2.0, 0.0, 3.0]}
    assert_same(plane, {**values, "friction.mu": [0.1, 0.2, 0.3, -1.0]})
    circle = runout.case_from_dict(
        {"track": {"circle": {"radius": 100}}, "release": {"theta_deg": 200}, "friction": {"phi_deg": 20}}
    )
    assert_same(circle, {"release.slope_deg": [10.0, 45.0, 89.0, 90.0, 0.0], "friction.mu": [0.1, 0.2, 0.3, 0.4, 0.5]})


@pytest.mark.parametrize("key", ["track.circle.radius", "friction.xi", "g"])
def test_keys_without_a_path_for_the_case_go_through_the_document(key):
    circle = runout.case_from_dict(
        {"track": {"circle": {"radius": 100}}, "release": {"slope_deg": 40}, "friction": {"mu": 0.2}}
    )
    assert key not in PATHS or not PATHS[key].applies(circle)
    assert_same(circle, {key: [10.0, -1.0]})
