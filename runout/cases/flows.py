"""The keys of a flow-slide in case files (SPEC §4.2): ``model``, the mass in ``release``, ``flow``.

A document's ``model`` is ``block`` (the default) or ``flow``. A flow's ``release`` gives the
block's release keys (the top of the mass) and the mass's ``length``, ``thickness`` and
``shape``; ``flow`` its ``earth_pressure`` and ``elements``. Voellmy's law on a flow takes ``xi``
alone: the drag uses the flow's own thickness. The block's document is what remains once the
flow keys are read, so that the track readers see the keys they know.
"""

from __future__ import annotations

import math

from ..physics.flow import EarthPressure
from ..physics.flow_release import FEWEST_ELEMENTS, MOST_ELEMENTS, SHAPES, FlowSpec, Release, room_on_track
from .checks import POSITIVE, Invalid, check_keys, length_bounds, mapping_of, number, show

#: The models a case may name, the default first.
MODEL_NAMES = ("block", "flow")
#: The keys of ``release`` that only a flow has.
MASS_KEYS = ("length", "thickness", "shape")
FLOW_KEYS = ("earth_pressure", "elements")
#: The default resolution (SPEC §4.2).
DEFAULT_ELEMENTS = 200


def read_model(document: dict) -> str:
    """The document's ``model``: one of :data:`MODEL_NAMES`, with a "did you mean" for another."""
    model = document.get("model", "block")
    if not isinstance(model, str):
        raise Invalid("model", f"must be one of {', '.join(MODEL_NAMES)}, got {show(model)}")
    if model not in MODEL_NAMES:
        import difflib

        hint = difflib.get_close_matches(model, MODEL_NAMES, n=1)
        suggestion = f"; did you mean '{hint[0]}'?" if hint else ""
        raise Invalid("model", f"unknown model {model!r}{suggestion} (allowed: {', '.join(MODEL_NAMES)})")
    return model


def block_document(document: dict, model: str) -> dict:
    """The document the block's readers see: a flow's own keys taken out (a block's refused)."""
    release = document.get("release")
    friction = document.get("friction")
    if model == "block":
        if "flow" in document:
            raise Invalid("flow", "applies to model: flow (add model: flow for a mass that spreads)")
        if isinstance(release, dict):
            for key in MASS_KEYS:
                if key in release:
                    raise Invalid(f"release.{key}", "applies to model: flow (the mass of a flow-slide)")
        return document
    stripped = dict(document)
    stripped.pop("flow", None)
    stripped.pop("model", None)
    if isinstance(release, dict):
        stripped["release"] = {key: value for key, value in release.items() if key not in MASS_KEYS}
    if isinstance(friction, dict):
        if "thickness" in friction:
            raise Invalid(
                "friction.thickness",
                "applies to a single block; a flow's Voellmy drag uses its own local thickness: give xi alone",
            )
        if "xi" in friction:  # a placeholder for the law's reader: see flow_friction
            stripped["friction"] = {**friction, "thickness": 1.0}
    return stripped


def flow_friction(friction, model: str):
    """A flow's basal law: a drag with a thickness of its own (Voellmy's) has none (inf, never read:
    the flow uses its local thickness)."""
    if model == "flow" and hasattr(friction, "thickness"):
        import dataclasses

        return dataclasses.replace(friction, thickness=math.inf)
    return friction


def read_flow(document: dict, problem) -> FlowSpec:
    """The flow keys of a ``model: flow`` document, checked against its block ``problem``."""
    release = mapping_of(document.get("release", {}), "release", tuple(document.get("release", {})))
    for key in ("length", "thickness"):
        if key not in release:
            raise Invalid(f"release.{key}", f"is required for model: flow ({POSITIVE['allowed']})")
    length = number(release, "length", "release", **length_bounds())
    thickness = number(release, "thickness", "release", **POSITIVE)
    shape = release.get("shape", "slab")
    if shape not in SHAPES:
        raise Invalid("release.shape", f"must be one of {', '.join(SHAPES)}, got {show(shape)}")
    room = room_on_track(problem.track)
    if length > room:
        raise Invalid(
            "release.length",
            f"{length:g} m does not fit on the track: {room:.6g} m from the release to the"
            f" {'end of the survey' if hasattr(problem.track, 'ground') else 'foot'}",
        )
    spec = mapping_of(document.get("flow", {}), "flow", FLOW_KEYS)
    check_keys(spec, FLOW_KEYS, "flow")
    elements = DEFAULT_ELEMENTS
    if "elements" in spec:
        value = spec["elements"]
        whole = isinstance(value, (int, float)) and not isinstance(value, bool) and float(value).is_integer()
        if not whole or not FEWEST_ELEMENTS <= value <= MOST_ELEMENTS:
            raise Invalid(
                "flow.elements", f"must be a whole number from {FEWEST_ELEMENTS} to {MOST_ELEMENTS}, got {show(value)}"
            )
        elements = int(value)
    return FlowSpec(Release(length, thickness, shape), read_earth_pressure(spec, problem.friction.mu), elements)


def read_earth_pressure(spec: dict, mu: float) -> EarthPressure:
    """``flow.earth_pressure``: a number >= 0 (1, isotropic, by default) or ``{internal_friction_deg: φ}``."""
    if "earth_pressure" not in spec:
        return EarthPressure.isotropic(1.0)
    value = spec["earth_pressure"]
    if isinstance(value, dict):
        mapping_of(value, "flow.earth_pressure", ("internal_friction_deg",))
        if "internal_friction_deg" not in value:
            raise Invalid("flow.earth_pressure.internal_friction_deg", "is required (degrees in (0, 90))")
        phi = number(
            value, "internal_friction_deg", "flow.earth_pressure", low=0.0, high=90.0, low_open=True,
            high_open=True, allowed="degrees in (0, 90)",
        )  # fmt: skip
        delta = math.degrees(math.atan(mu))
        if phi < delta:
            raise Invalid(
                "flow.earth_pressure.internal_friction_deg",
                f"{phi:g}° is below the bed friction angle δ = atan µ = {delta:.4g}°: Savage & Hutter's"
                " earth pressure needs φ >= δ",
            )
        return EarthPressure.savage_hutter(math.radians(phi), math.atan(mu))
    number(spec, "earth_pressure", "flow", low=0.0, allowed="a coefficient K >= 0, or {internal_friction_deg: φ}")
    return EarthPressure.isotropic(float(value))
