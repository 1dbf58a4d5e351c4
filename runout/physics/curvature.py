"""The method of curvature (Davis; lecture §8) for ``y'' = f(y, y')``, many lanes at once.

Base step (8.4): ``y`` advances by its Taylor polynomial and ``y'`` becomes the slope
of the osculating circle of the solution curve. Alone it is first order (SPEC §1.6),
so each macro step of size ``H`` is taken with ``n = 1, 2, …, 6`` base steps and the
results are extrapolated to zero step size (Aitken–Neville, as in Deuflhard's
extrapolated Euler code EULEX). The difference of the last two extrapolants controls
``H``. A base step is rejected, and ``H`` shrunk, when the recursion's denominator
comes near zero or the curvature estimate (8.5) says the circle is far from its line.

Each lane (one run) has its own state, step size and events; lanes advance in
lockstep as numpy arrays, and a lane's state has a component axis, ``(components,
lanes)``: a block is one component, the coupled mass elements of a flow would be many.
The integrator knows nothing of tracks or friction: it takes a :class:`LaneSystem` (the
right-hand side and the named monitors of any lanes) and :class:`Event` objects
(:class:`Reach`, :class:`Halt`, or any with a change of state to apply), located inside
a step by Newton's method on the macro-step size. Maxima of the monitors are recorded on
the way, with the time at which each occurs. :meth:`Outcome.solution` evaluates a
recorded lane between its steps (dense output).

The integrator also carries ``q' = d(y, y')`` by the trapezoidal rule in the same
extrapolation, which gives the work dissipated by friction for the energy balance.

The parts, one module each: :mod:`.extrapolation` (the step), :mod:`.events`,
:mod:`.peaks`, :mod:`.outcome` and :mod:`.solver` (:class:`CurvatureSolver` and
:func:`integrate`); this module gathers their public names.
"""

from .events import Event, Halt, Reach
from .extrapolation import CURVATURE_ESTIMATE_LIMIT, ORDER, SUBSTEPS, LaneSystem, curvature_step, extrapolated_step
from .outcome import FAILED, NON_FINITE, DenseOutput, NonFiniteState, Outcome, Trajectory
from .peaks import PEAK_SAMPLES
from .solver import CurvatureSolver, Settings, StepInterpolant, integrate

__all__ = [
    "CURVATURE_ESTIMATE_LIMIT",
    "FAILED",
    "NON_FINITE",
    "ORDER",
    "PEAK_SAMPLES",
    "SUBSTEPS",
    "CurvatureSolver",
    "DenseOutput",
    "Event",
    "Halt",
    "LaneSystem",
    "NonFiniteState",
    "Outcome",
    "Reach",
    "Settings",
    "StepInterpolant",
    "Trajectory",
    "curvature_step",
    "extrapolated_step",
    "integrate",
]
