"""One registry of the track families and the basal laws the engine knows (issue 20).

A track family is a class with the :class:`~.tracks.Track` protocol (its ``lanes`` class
method builds the :class:`~.tracks.TrackLanes` form the integrator sees); a basal law a
class with the :class:`~.friction.FrictionLaw` protocol (its ``lanes`` builds the
:class:`~.friction.FrictionLanes` form). That is all the method of curvature needs. What
else a family or a law brings is its entry here, one :class:`Family` or :class:`Law`:

- a family's exact solvers (``--method exact``): one problem at a time (``exact``, the test
  oracle), many in lockstep (``exact_lanes``), and the lanes and columns of a µ sweep
  without a problem per value (``swept``);
- a family's motion of its own, where its block does not simply slide down to a foot (the
  profile's: it turns back and flies), which ``solve_curvature`` hands its problems to;
- a law's closed forms on a family (Voellmy's law on a plane) and the input keys the
  records report of it (Voellmy's ``xi`` and ``thickness``).

A family or a law without an entry still runs by the method of curvature. The YAML side
of a family or a law (its keys in a case file) is its entry in ``runout/cases/schema.py``.
Adding one: ``docs/architecture.md``, "Adding a track family" and "Adding a basal law".
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import reduce
from importlib import import_module

from .friction import Coulomb
from .profile_track import ProfileTrack
from .tracks import PlaneTrack, SpiralTrack
from .voellmy import Voellmy


def imported(module: str, name: str) -> Callable:
    """The function ``name`` (dotted: ``Class.method``) of this package's ``module``, imported when
    first called: a run by the method of curvature and ``import runout`` import no exact solver."""

    def call(*args, **kwargs):
        return reduce(getattr, name.split("."), import_module(f"{__package__}.{module}"))(*args, **kwargs)

    call.__name__ = call.__qualname__ = name
    return call


@dataclass(frozen=True)
class Family:
    """A track family's entry: what it brings beyond the :class:`~.tracks.Track` protocol.

    The exact solvers take problems with Coulomb friction (a law's closed forms on the family
    are the law's :attr:`Law.closed_forms`) and return ``Runout`` objects, the lockstep one a
    list in order with an exception in place of a problem that failed.
    """

    track: type  #: the track class
    name: str  #: as messages name the family: ``spiral``, ``plane``, ``profile``
    #: ``exact(problem) -> Runout``: the exact method for one released problem, the test oracle
    exact: Callable | None = None
    #: ``exact_lanes(problems) -> list``: the exact method for many released problems, in lockstep
    exact_lanes: Callable | None = None
    #: ``(lanes(problem, mu), columns(lanes))``: a µ sweep of one problem as columns (its lanes, what they give)
    #: (:func:`~.exact_lanes.swept_columns` says what they are); None if the family has no such form
    swept: tuple | None = None
    #: ``motion(problems, settings, record) -> list``: the family's own motion for the method of
    #: curvature, one result per problem; None for a block that slides down to the foot
    motion: Callable | None = None
    #: whether the exact method is written without the curvature term too (``curvature: false``)
    exact_without_curvature: bool = False
    #: names of the track's attributes the records report (a profile's ``smoothing_rms``)
    inputs: tuple[str, ...] = ()


@dataclass(frozen=True)
class Law:
    """A basal law's entry: what it brings beyond the :class:`~.friction.FrictionLaw` protocol."""

    law: type  #: the law class
    name: str  #: as results name it (the class's ``law``)
    #: names of the law's fields the records report besides µ (Voellmy's ``xi`` and ``thickness``)
    inputs: tuple[str, ...] = ()
    #: track class → ``(solve one problem, solve many)``: the exact method with this law on that family
    closed_forms: dict = field(default_factory=dict)


FAMILIES: dict[type, Family] = {
    family.track: family
    for family in (
        Family(
            SpiralTrack,
            "spiral",
            exact=imported("exact", "solve_spiral"),
            exact_lanes=imported("exact_lanes", "solve_spirals"),
            swept=(imported("spiral_integrals", "SpiralIntegrals.swept"), imported("exact_lanes", "spiral_columns")),
        ),
        Family(
            PlaneTrack,
            "plane",
            exact=imported("exact", "solve_plane"),
            exact_lanes=imported("exact_lanes", "solve_planes"),
            swept=(imported("exact_lanes", "PlaneMotions.swept"), imported("exact_lanes", "plane_columns")),
            exact_without_curvature=True,
        ),
        Family(
            ProfileTrack,
            "profile",
            exact=imported("profile_legs", "solve_profile_exact"),
            exact_lanes=imported("profile_legs", "solve_profiles_exact"),
            motion=imported("profile_motion", "solve_profiles"),
            exact_without_curvature=True,
            inputs=("smoothing_rms",),
        ),
    )
}

LAWS: dict[type, Law] = {
    law.law: law
    for law in (
        Law(Coulomb, "coulomb"),
        Law(
            Voellmy,
            "voellmy",
            inputs=("xi", "thickness"),
            closed_forms={
                PlaneTrack: (imported("exact", "solve_plane_voellmy"), imported("exact_lanes", "solve_planes_voellmy"))
            },
        ),
    )
}


def family_of(track) -> Family | None:
    """The entry of ``track``'s family; None for a family without one (it runs by the method of curvature)."""
    return FAMILIES.get(type(track))


def law_of(friction) -> Law | None:
    """The entry of ``friction``'s law; None for a law without one."""
    return LAWS.get(type(friction))


def own_motion(track) -> Callable | None:
    """The motion of ``track``'s family of its own (:attr:`Family.motion`), or None."""
    family = family_of(track)
    return None if family is None else family.motion


def inputs(problem) -> dict:
    """What the records report of ``problem``'s law and track beyond µ: every registered law's and
    family's input keys (:attr:`Law.inputs`, :attr:`Family.inputs`), None where ``problem`` has not that key."""
    values = {key: None for entry in (*LAWS.values(), *FAMILIES.values()) for key in entry.inputs}
    for entry, item in ((law_of(problem.friction), problem.friction), (family_of(problem.track), problem.track)):
        if entry is not None:
            values.update({key: getattr(item, key) for key in entry.inputs})
    return values
