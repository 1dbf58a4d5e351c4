"""Probabilistic run-out: Monte Carlo over the ``uncertain`` block of a case (SPEC §3.3, §3.5).

Each sample sets every uncertain key to a draw of its distribution; the samples run in
lockstep. A draw the case cannot take (the case validator refuses it: µ < 0, ξ <= 0, a
slope above 90°, …) is drawn again, the whole sample, so that the samples follow the
distributions restricted to the values the case can take. Draws are quantiles of uniforms
from ``numpy.random.default_rng(seed)``, parameter by parameter in the order of the block:
the same seed gives the same numbers on any machine. With ``lhs=True`` the uniforms of each
parameter form a Latin hypercube (one in each of ``samples`` equal strata, the strata paired
at random); a sample drawn again is then an ordinary random draw.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from functools import cached_property
from statistics import NormalDist

import numpy as np

from .api import _check, simulate_iter
from .cases import Case, CaseError
from .columns import RunColumns
from .distributions import describe
from .parameters import cases_at
from .physics.curvature import Settings
from .results import Result

#: The quantities summarised, and the quantiles reported of each.
QUANTITIES = ("L", "past_foot", "stop_x", "v_foot", "H_over_L", "v_max", "reach_x")
QUANTILES = {"p05": 0.05, "p10": 0.10, "p50": 0.50, "p90": 0.90, "p95": 0.95}
#: Refused draws allowed, as a multiple of the samples, before the study gives up.
MOST_REDRAWS = 10
CONFIDENCE = 0.95


class StudyError(ValueError):
    """A study that cannot be run: no uncertain block, or distributions the case mostly cannot take."""


def quantile(ordered: np.ndarray, level: float) -> float:
    """The ``level`` quantile of sorted values, linear between order statistics (numpy's default).

    Infinite values are allowed: between a finite and an infinite neighbour the quantile is infinite.
    """
    position = (ordered.size - 1) * level
    below, above = math.floor(position), math.ceil(position)
    low, high = float(ordered[below]), float(ordered[above])
    return low if low == high else low + (position - below) * (high - low)


def summary(values: np.ndarray) -> dict:
    """Mean, sample sd and quantiles of the values that exist (``nan`` marks one that does not).

    ``count`` is how many exist. With an infinite value (an unbounded run-out) the mean is
    ``inf`` and the sd does not exist (None).
    """
    present = np.sort(values[~np.isnan(values)])
    record = {"mean": None, "sd": None, **dict.fromkeys(QUANTILES), "count": int(present.size)}
    if present.size == 0:
        return record
    finite = bool(np.all(np.isfinite(present)))
    record["mean"] = float(np.mean(present)) if finite else math.inf
    if finite and present.size > 1:
        record["sd"] = float(np.std(present, ddof=1))
    record.update({name: quantile(present, level) for name, level in QUANTILES.items()})
    return record


def wilson_interval(successes: int, trials: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson's score interval for a binomial probability from ``successes`` in ``trials``.

    References
    ----------
    .. [1] E. B. Wilson, "Probable inference, the law of succession, and statistical
       inference", J. Am. Stat. Assoc. 22, 209–212 (1927).
    """
    z = NormalDist().inv_cdf(0.5 + 0.5 * confidence)
    share, spread = successes / trials, z * z / trials
    centre = (share + 0.5 * spread) / (1.0 + spread)
    half = math.sqrt(share * (1.0 - share) / trials + 0.25 * spread / trials) * z / (1.0 + spread)
    low = 0.0 if successes == 0 else max(0.0, centre - half)  # exactly, not the rounding of centre − half
    return low, 1.0 if successes == trials else min(1.0, centre + half)


def _uniforms(count: int, parameters: int, rng: np.random.Generator, lhs: bool) -> np.ndarray:
    """``count × parameters`` uniforms in [0, 1), a column per parameter, drawn in that order."""
    columns = []
    for _ in range(parameters):
        if lhs:
            strata = rng.permutation(count)
            columns.append((strata + rng.random(count)) / count)
        else:
            columns.append(rng.random(count))
    return np.column_stack(columns) if columns else np.empty((count, 0))


def _draws(distributions, uniforms: np.ndarray) -> np.ndarray:
    return np.column_stack([law.quantile(uniforms[:, j]) for j, law in enumerate(distributions)])


def sample_cases(case: Case, samples: int, seed: int, lhs: bool = False):
    """The drawn values (``samples × keys``), the case of each sample, and how many draws were refused.

    A sample the case cannot take is drawn again (all its keys) until every sample is valid.
    """
    if not case.uncertain:
        raise StudyError("the case has no uncertain block to sample (dotted case keys and their distributions)")
    keys = [key for key, _ in case.uncertain]
    distributions = [law for _, law in case.uncertain]
    plain = {key: value for key, value in case.mapping.items() if key != "uncertain"}
    base = dataclasses.replace(case, mapping=plain, uncertain=())
    rng = np.random.default_rng(seed)
    values = _draws(distributions, _uniforms(samples, len(keys), rng, lhs))
    cases, pending, redrawn = [None] * samples, list(range(samples)), 0
    while True:
        refused = []
        for index, item in zip(pending, cases_at(base, {key: values[pending, j] for j, key in enumerate(keys)})):
            if isinstance(item, CaseError):
                refused.append(index)
                reason = item
            else:
                cases[index] = item
        if not refused:
            return values, cases, redrawn
        redrawn += len(refused)
        if redrawn > MOST_REDRAWS * samples:
            raise StudyError(
                f"{redrawn} draws were values the case cannot take (the last: {reason.key}:"
                f" {reason.message}); narrow the distributions of the uncertain block"
            )
        values[refused] = _draws(distributions, _uniforms(len(refused), len(keys), rng, lhs=False))
        pending = refused


_OUTCOME_NAMES = ("released", "reached_foot", "unbounded", "L", "H", "H_over_L", "stop_x", "stop_z", "past_foot",
                  "v_foot", "v_max", "reach_x")  # fmt: skip
#: A flow-slide's (SPEC §4.3): its front and centre of mass at rest, P(front beyond x) and P(centre of mass beyond x).
FLOW_QUANTITIES = ("L_front", "L_com", "front_x", "com_x", "H_over_L_front", "H_over_L_com", "v_max", "v_front_max",
                   "h_max_deposit")  # fmt: skip
_FLOW_OUTCOME_NAMES = ("released", *FLOW_QUANTITIES, "deposit_length")


def _outcomes(columns: RunColumns) -> dict[str, np.ndarray]:
    """The quantities of the runs as the study counts them: an unbounded run-out stops and reaches
    beyond every x (``inf``); ``v_foot`` of the runs that reach the foot."""
    found = {name: columns.column(name) for name in _OUTCOME_NAMES}
    for name in ("stop_x", "past_foot", "reach_x"):
        found[name] = np.where(found["unbounded"], math.inf, found[name])
    found["v_foot"] = np.where(found["reached_foot"], found["v_foot"], math.nan)
    return found


@dataclass(frozen=True)
class Study:
    """Monte Carlo run-out of a case: the drawn values and the run of each sample."""

    case: Case
    keys: tuple[str, ...]
    draws: np.ndarray  #: samples × keys, the values set
    seed: int
    lhs: bool
    redrawn: int  #: draws the case could not take, drawn again
    results: tuple[Result, ...]

    @property
    def flow(self) -> bool:
        """Whether the case is a flow-slide: the study counts its front and centre of mass."""
        return self.case.model == "flow"

    @property
    def quantities(self) -> tuple[str, ...]:
        """What the statistics summarise: :data:`QUANTITIES`, or a flow's :data:`FLOW_QUANTITIES`."""
        return FLOW_QUANTITIES if self.flow else QUANTITIES

    @property
    def outcome_names(self) -> tuple[str, ...]:
        return _FLOW_OUTCOME_NAMES if self.flow else _OUTCOME_NAMES

    @cached_property
    def outcomes(self) -> dict[str, np.ndarray]:
        """Per sample: the summarised quantities (``nan`` where one does not exist, ``inf`` for no end),
        and ``released``, ``reached_foot``, ``unbounded``, ``H``, ``stop_z`` (a flow: its own, and ``released``)."""
        columns = RunColumns.of_results(self.results)
        if self.flow:
            return {name: columns.column(name) for name in _FLOW_OUTCOME_NAMES}
        return _outcomes(columns)

    @property
    def samples(self) -> int:
        return len(self.results)

    def statistics(self) -> dict[str, dict]:
        """For each of :data:`QUANTITIES`, its :func:`summary` over the samples where it exists."""
        return {name: summary(self.outcomes[name]) for name in self.quantities}

    def exceedance(self, x: float, of: str | None = None) -> tuple[float, tuple[float, float]]:
        """P(stop beyond ``x``): the share of samples stopping at an x greater than ``x`` (an
        unbounded run-out does), and its Wilson interval; with ``of="reach_x"``, P(reach beyond
        ``x``): the block gets there, whether or not it slides back. A flow's default is its front
        (``front_x``); ``of="com_x"`` its centre of mass."""
        of = of or ("front_x" if self.flow else "stop_x")
        beyond = int(np.count_nonzero(self.outcomes[of] > x))
        return beyond / self.samples, wilson_interval(beyond, self.samples)

    def values(self, beyond=()) -> dict:
        """The record of ``runout probabilistic`` (SPEC §3.5), with P(stop beyond x) and P(reach beyond x)
        for each x of ``beyond``."""
        exceedances = []
        for x in beyond:
            probability, interval = self.exceedance(x)
            if self.flow:  # P(front beyond x), P(centre of mass beyond x)
                centre, centre_interval = self.exceedance(x, "com_x")
                exceedances.append({"x": x, "probability": probability, "ci95": list(interval),
                                    "com_probability": centre, "com_ci95": list(centre_interval)})  # fmt: skip
                continue
            reached, reach_interval = self.exceedance(x, "reach_x")
            exceedances.append({
                "x": x, "probability": probability, "ci95": list(interval),
                "reach_probability": reached, "reach_ci95": list(reach_interval),
            })  # fmt: skip
        return {
            "name": self.case.name,
            "samples": self.samples,
            "seed": self.seed,
            "lhs": self.lhs,
            "redrawn": self.redrawn,
            "method": self.results[0].method,
            "uncertain": {key: describe(law) for key, law in self.case.uncertain},
            "released_fraction": float(np.mean(self.outcomes["released"])),
            "stats": self.statistics(),
            "beyond": exceedances,
        }

    def sample_rows(self):
        """One record per sample: its number, the values drawn and what the run gives."""
        outcomes = self.outcomes
        for index in range(self.samples):
            drawn = {key: float(value) for key, value in zip(self.keys, self.draws[index])}
            record = {"sample": index + 1, **drawn, "motion": self.results[index].motion}
            for name in self.outcome_names:
                value = outcomes[name][index].item()
                record[name] = None if isinstance(value, float) and math.isnan(value) else value
            yield record


def monte_carlo(
    case: Case, samples: int = 1000, seed: int = 0, lhs: bool = False, method: str = "curvature",
    tol: float = Settings.tolerance, progress=None,
) -> Study:  # fmt: skip
    """Run-out of ``samples`` draws of the case's ``uncertain`` block, in lockstep: a :class:`Study`.

    ``progress(count)``, if given, is called as batches of runs finish. Raises
    :class:`StudyError` if the case has no uncertain block or the case refuses most draws,
    and :class:`~.api.SimulationError` for a sample the engine cannot compute.
    """
    _check(method, "raise")
    if samples < 1:
        raise ValueError(f"samples must be at least 1, got {samples}")
    draws, cases, redrawn = sample_cases(case, samples, seed, lhs)
    results = []
    for result in simulate_iter(cases, method, tol):
        results.append(result)
        if progress is not None:
            progress(1)
    keys = tuple(key for key, _ in case.uncertain)
    return Study(case, keys, draws, seed, lhs, redrawn, tuple(results))
