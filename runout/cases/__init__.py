"""Case files: YAML documents in, validated :class:`Case` objects out (SPEC §2.1).

Every input check and every unit conversion (degrees to radians) happens here, once.
A bad document becomes a :class:`CaseError` naming the file, the document, the key,
the value and what is allowed; the other documents are still read.

The modules, one job each: ``loader`` (YAML documents: the C loader, each key once, where a
problem is), ``checks`` (the checks of values), ``schema`` (the registry of track kinds and
basal laws, ``entries`` their shapes) with the readers of each kind in ``spirals`` and
``profiles`` (the surveyed ground and its cache) and of each law in ``laws``; ``case``
(:class:`Case`, :class:`CaseError`, reading files), ``editing`` (:func:`with_values`) and
``uncertain`` (the ``uncertain`` block).
"""

from .case import TOP_KEYS, Case, CaseError, build_case, case_from_dict, iter_cases, read_cases
from .checks import LARGEST_LENGTH, LARGEST_SPEED, SMALLEST_LENGTH, STANDARD_GRAVITY
from .editing import ALTERNATIVES, with_values
from .loader import CaseLoader as _Loader
from .profiles import DEM_KEYS, PROFILE_KEYS
from .profiles import cached_ground as _ground
from .spirals import fit_points

__all__ = [
    "ALTERNATIVES",
    "DEM_KEYS",
    "LARGEST_LENGTH",
    "LARGEST_SPEED",
    "PROFILE_KEYS",
    "SMALLEST_LENGTH",
    "STANDARD_GRAVITY",
    "TOP_KEYS",
    "Case",
    "CaseError",
    "build_case",
    "case_from_dict",
    "fit_points",
    "iter_cases",
    "read_cases",
    "with_values",
    "_Loader",
    "_ground",
]
