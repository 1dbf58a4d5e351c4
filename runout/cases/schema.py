"""The registry of case files: one entry per track kind and per basal law, and the readers that use it.

``KINDS`` holds a :class:`~.entries.TrackKind` per key of ``track`` and ``LAWS`` a
:class:`~.entries.LawKeys` per basal law, each by its name. A new kind or law is its reader
(or builder) in a module of its own and one entry here (or added to the dictionary at run
time); :func:`read_track` and :func:`read_friction` need no change. The physics side of a
family or a law (exact solvers, motion of its own, the records' inputs) is its entry in
:mod:`runout.physics.registry`.
"""

from __future__ import annotations

import math
from functools import partial

from . import laws, profiles, spirals
from .checks import Invalid, check_keys, mapping_of, number, one_of
from .entries import LawKeys, TrackKind, TrackReading

#: The track kinds, in the order messages list them.
KINDS = {
    kind.name: kind
    for kind in (
        TrackKind("spiral", ("a", "k", "alpha_deg"), partial(spirals.read_spiral, spirals.spiral_shape, "spiral")),
        TrackKind("circle", ("radius",), partial(spirals.read_spiral, spirals.circle_shape, "circle")),
        TrackKind("polar", ("p1", "p2"), partial(spirals.read_spiral, spirals.polar_shape, "polar")),
        TrackKind("survey", ("p1", "p2"), spirals.read_survey),
        TrackKind("plane", ("slope_deg", "height"), spirals.read_plane),
        TrackKind(
            "profile", profiles.PROFILE_KEYS, profiles.read_profile, surveyed=True, check=profiles.check_profile_release
        ),
        TrackKind("dem", profiles.DEM_KEYS, profiles.read_dem, surveyed=True, check=profiles.check_dem_release),
    )
}
#: The basal laws; a document has the one whose keys it gives, Coulomb's (no keys of its own) if none.
LAWS = {
    law.name: law
    for law in (
        LawKeys("Coulomb", (), laws.coulomb),
        LawKeys(
            "Voellmy",
            ("xi", "thickness"),
            laws.voellmy,
            needs="Voellmy's drag g v²/(ξ h) needs both xi [m/s²] and thickness [m]",
        ),
    )
}


def track_kind(document: dict) -> TrackKind:
    """The kind of the document's track and its mapping's keys checked: a surveyed kind's first,
    then the other keys of ``track`` (only one kind may be given)."""
    names, track = tuple(KINDS), document.get("track")
    surveyed = [kind for kind in KINDS.values() if kind.surveyed and isinstance(track, dict) and kind.name in track]
    if surveyed:
        kind = surveyed[0]
        mapping_of(track[kind.name], f"track.{kind.name}", kind.keys)
        check_keys(track, names, "track")
        if len(track) > 1:
            raise Invalid("track", f"give exactly one of {', '.join(names)}")
        return kind
    if "track" not in document:
        raise Invalid("track", f"is required: a mapping with one of {', '.join(names)}")
    track = mapping_of(track, "track", names)
    kind = KINDS[one_of(track, names, "track")]
    mapping_of(track[kind.name], f"track.{kind.name}", kind.keys)
    return kind


def read_track(document: dict, source: str) -> tuple[TrackKind, TrackReading]:
    """The document's track kind and what its reader makes of the document."""
    kind = track_kind(document)
    reading = kind.read(document, document["track"][kind.name], source)
    if not kind.surveyed and "restitution" in document:
        raise Invalid("restitution", "applies to profile tracks, where a flying block lands")
    return kind, reading


def read_friction(document: dict):
    """The basal law of ``friction``: µ from ``mu`` or ``phi_deg``, and the law whose keys are given (SPEC §3.2)."""
    drag = "".join(f", and for {law.name} {' and '.join(law.keys)}" for law in LAWS.values() if law.keys)
    if "friction" not in document:
        raise Invalid("friction", f"is required: give mu (>= 0) or phi_deg (0 to 90){drag}")
    spec = mapping_of(
        document["friction"], "friction", ("mu", "phi_deg", *(key for law in LAWS.values() for key in law.keys))
    )
    if one_of(spec, ("mu", "phi_deg"), "friction") == "mu":
        mu = number(spec, "mu", "friction", low=0.0, allowed="a friction coefficient >= 0")
    else:
        phi = number(spec, "phi_deg", "friction", low=0.0, high=90.0, high_open=True, allowed="degrees in [0, 90)")
        mu = math.tan(math.radians(phi))
    given = [law for law in LAWS.values() if any(key in spec for key in law.keys)] or [
        law for law in LAWS.values() if not law.keys
    ]
    if len(given) > 1:
        raise Invalid("friction", f"give the keys of one law, not of {' and '.join(law.name for law in given)}")
    law = given[0]
    present = [key for key in law.keys if key in spec]
    missing = [key for key in law.keys if key not in spec]
    if missing:
        raise Invalid(f"friction.{missing[0]}", f"is required with friction.{present[0]}: {law.needs}")
    return law.build(mu, spec)
