"""The shapes of the entries of the case files' registry (``schema.py``): a track kind and a basal law.

A track kind is a key of ``track`` (``track.spiral``, ``track.profile``, …) with its own keys
and a reader that turns its part of a document into a track; a basal law is a set of keys
of ``friction`` beyond the Coulomb part (``mu`` or ``phi_deg``, which every law has) and a
builder. Readers and builders raise :class:`~.checks.Invalid` naming the key at fault.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class TrackReading:
    """What a track kind's reader makes of a document: the track and the release speed [m/s]."""

    track: object  #: the track (:class:`~runout.physics.tracks.Track`), from the release on
    speed: float  #: the release speed [m/s]
    notes: tuple = ()  #: what the reader noticed but did not refuse, as text
    map_path: object = None  #: the path on the map of a track along a DEM (:class:`runout.dem.MapPath`)
    release_slope_deg: float | None = None  #: the release slope as the document gives it [°], if it does


@dataclass(frozen=True)
class TrackKind:
    """A key of ``track`` in case files and how to read it.

    ``read(document, spec, source)`` gets the whole document (for ``release``), the kind's own
    mapping ``spec`` (its keys already checked against ``keys``) and the file's name (for files
    named beside it), and returns a :class:`TrackReading`.
    """

    name: str  #: the key in ``track``
    keys: tuple[str, ...]  #: the keys of its mapping
    read: Callable[[dict, dict, str], TrackReading]
    #: whether the ground is a surveyed line, x downhill: its mapping is read before the other keys of
    #: ``track``, and it takes ``restitution`` (a flying block lands on it)
    surveyed: bool = False
    #: ``check(problem) -> notes``: a check of the whole problem once the law is known, or None
    check: Callable | None = None


@dataclass(frozen=True)
class LawKeys:
    """A basal law in case files: its keys of ``friction`` besides ``mu`` or ``phi_deg``.

    A document has the law whose keys it gives (Coulomb's has none); ``build(mu, spec)`` makes
    the law from the Coulomb coefficient and the ``friction`` mapping.
    """

    name: str  #: as messages name the law (``Voellmy``)
    keys: tuple[str, ...]  #: its keys of ``friction``; all are required together
    build: Callable[[float, dict], object]
    needs: str = ""  #: why its keys come together, for the message naming a missing one
