"""The registry (issue 20): a new track kind or basal law is its module and its entries, nothing else."""

import dataclasses
import math
from pathlib import Path

import pytest
from conftest import G
from test_engine import CircleTrack, QuadraticDrag

import runout
from runout.cases import schema
from runout.cases.checks import POSITIVE, number, required
from runout.cases.entries import LawKeys, TrackKind, TrackReading
from runout.physics import registry
from runout.physics.exact import exact_solver
from runout.physics.friction import Coulomb
from runout.physics.profile_motion import ProfileTrack
from runout.physics.runout import Problem, solve_curvature
from runout.results import inputs

CASES = Path(__file__).resolve().parent.parent / "cases"


def read_arc(document, spec, source):
    """``track.arc``: test_engine's circular arc from a case file."""
    radius = required(spec, "radius", "track.arc", **POSITIVE)
    slope = required(spec, "release_deg", "track.arc", low=0.0, high=90.0, low_open=True, allowed="degrees in (0, 90]")
    return TrackReading(CircleTrack(radius, math.radians(slope)), 0.0)


def test_a_new_track_kind_is_its_reader_and_its_entry(monkeypatch):
    monkeypatch.setitem(schema.KINDS, "arc", TrackKind("arc", ("radius", "release_deg"), read_arc))
    case = runout.case_from_dict({"track": {"arc": {"radius": 100.0, "release_deg": 40.0}}, "friction": {"mu": 0.2}})
    assert case.track_kind == "arc" and case.problem == Problem(CircleTrack(100.0, math.radians(40.0)), Coulomb(0.2))
    (run,), _, _ = solve_curvature([case.problem])
    assert run.reached_foot and run.v_foot > 0.0
    with pytest.raises(runout.CaseError, match="track.arc.radius: -1 is out of range: a positive length in metres"):
        runout.case_from_dict({"track": {"arc": {"radius": -1, "release_deg": 40.0}}, "friction": {"mu": 0.2}})
    both = {"track": {"arc": {"radius": 1, "release_deg": 4}, "circle": {"radius": 1}}, "friction": {"mu": 0.2}}
    with pytest.raises(runout.CaseError, match=r"one of spiral, circle, polar, survey, plane, profile, dem, arc \(got"):
        runout.case_from_dict(both)
    with pytest.raises(ValueError, match="available for spiral, plane and profile tracks, not CircleTrack"):
        exact_solver(case.problem)


def drag_law(mu, spec):
    return QuadraticDrag(mu, number(spec, "drag", "friction", low=0.0, allowed="a drag >= 0 in 1/m"))


def test_a_new_law_is_its_builder_and_its_entries(monkeypatch):
    monkeypatch.setitem(schema.LAWS, "drag", LawKeys("quadratic drag", ("drag",), drag_law))
    monkeypatch.setitem(registry.LAWS, QuadraticDrag, registry.Law(QuadraticDrag, "drag", inputs=("drag",)))
    document = {"track": {"plane": {"slope_deg": 40, "height": 100}}, "friction": {"mu": 0.2, "drag": 0.01}}
    case = runout.case_from_dict(document)
    assert case.problem.friction == QuadraticDrag(0.2, 0.01)
    given = inputs(case)
    assert (given["drag"], given["xi"], given["thickness"]) == (0.01, None, None)
    with pytest.raises(runout.CaseError, match="friction.dra: unknown key; did you mean 'drag'"):
        runout.case_from_dict({**document, "friction": {"mu": 0.2, "dra": 1}})
    with pytest.raises(runout.CaseError, match="give the keys of one law, not of Voellmy and quadratic drag"):
        runout.case_from_dict({**document, "friction": {"mu": 0.2, "drag": 1, "xi": 1, "thickness": 1}})
    with pytest.raises(runout.CaseError, match="and for Voellmy xi and thickness, and for quadratic drag drag"):
        runout.case_from_dict({"track": document["track"]})


def test_the_profile_moves_by_its_registered_motion(monkeypatch):
    case = runout.read_cases(str(CASES / "profile-counter-slope.yaml"))[0]
    profile, seen = registry.FAMILIES[ProfileTrack], []

    def motion(problems, settings, record):
        seen.append(len(problems))
        return profile.motion(problems, settings, record)

    monkeypatch.setitem(registry.FAMILIES, ProfileTrack, dataclasses.replace(profile, motion=motion))
    spiral = runout.read_cases(str(CASES / "example2-frictional-spiral.yaml"))[0]
    results, _, _ = solve_curvature([case.problem, spiral.problem, case.problem])
    assert seen == [2] and results[0] == results[2] and results[1].method == "curvature"


def test_records_report_each_registered_law_and_family_input():
    voellmy = runout.read_cases(str(CASES / "voellmy-rock-avalanche.yaml"))[0]
    profile = runout.read_cases(str(CASES / "profile-counter-slope.yaml"))[0]
    law = voellmy.problem.friction
    assert registry.inputs(voellmy.problem) == {"xi": law.xi, "thickness": law.thickness, "smoothing_rms": None}
    assert registry.inputs(profile.problem)["smoothing_rms"] == profile.problem.track.smoothing_rms
    assert registry.inputs(Problem(CircleTrack(100.0, 0.5), QuadraticDrag(0.2, 0.01), G)) == dict.fromkeys(
        ("xi", "thickness", "smoothing_rms")
    )
