"""Empirical run-out beside the model: H/L against volume, and the α–β model (SPEC §3.5).

The functions a script or a notebook calls::

    import runout
    case = runout.read_cases("cases/example2-frictional-spiral.yaml")[0]
    comparison = runout.empirical_runout(1e6, "rockfall", runout.simulate(case))
    comparison.to_dict()            # the object of `runout empirical CASE --volume 1e6 --format json`
    runout.alpha_beta(case).to_dict()

The ground line of a case starts at its release: the release is the top of the mass for
the volume relations and the top of the path for the α–β model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .cases import Case
from .physics.alpha_beta import STANDARD, AlphaBeta, Calibration
from .physics.alpha_beta import alpha_beta as alpha_beta_model
from .physics.empirical import DATA_VOLUMES as DATA_VOLUMES  # the volumes the relations were fitted to [m³]
from .physics.empirical import MOVEMENTS as MOVEMENTS  # the types of movement of the relations
from .physics.empirical import VolumeRelation, check_volume, volume_relations
from .physics.empirical import outside_data as outside_data  # a volume far outside DATA_VOLUMES
from .physics.ground import GroundLine, ground_line, line_meets_ground
from .results import Result, json_ready


def _point(point):
    return None if point is None else {"x": point[0], "z": point[1]}


def _reach(ground: GroundLine, ratio: float) -> float:
    """Horizontal distance [m] from the top to where the line of slope ``ratio`` meets the ground."""
    return line_meets_ground(ground, ratio)[0] - ground.top[0]


@dataclass(frozen=True)
class RelationRunout:
    """One volume relation at one volume, and where it stops the mass on a ground line (if given)."""

    relation: VolumeRelation
    volume: float  #: [m³]
    ground: GroundLine | None = None  #: the case's ground from its release

    @property
    def H_over_L(self) -> float:
        return float(self.relation.ratio(self.volume))

    @property
    def band(self) -> tuple[float, float] | None:
        """``(low, high)`` H/L of the scatter band; None where the source gives none."""
        band = self.relation.band_ratios(self.volume)
        return None if band is None else (float(band[0]), float(band[1]))

    @property
    def stop(self) -> tuple[float, float] | None:
        """Where the line of slope H/L from the release meets the ground [m]; None without a ground line."""
        return None if self.ground is None else line_meets_ground(self.ground, self.H_over_L)

    @property
    def L(self) -> float | None:
        """Horizontal run-out from the release to :attr:`stop` [m]."""
        return None if self.ground is None else _reach(self.ground, self.H_over_L)

    @property
    def L_band(self) -> tuple[float, float] | None:
        """``(short, long)`` run-out [m] at the high and the low edge of the band."""
        if self.ground is None or self.band is None:
            return None
        low, high = self.band
        return _reach(self.ground, high), _reach(self.ground, low)

    def values(self) -> dict:
        relation, band, L_band = self.relation, self.band, self.L_band
        record = {
            "relation": relation.source,
            "movement": relation.movement,
            "path": relation.path,
            "events": relation.events,
            "intercept": relation.intercept,
            "slope": relation.slope,
            "H_over_L": self.H_over_L,
            "band": None if band is None else {"low": band[0], "high": band[1]},
            "travel_angle_deg": math.degrees(math.atan(self.H_over_L)),
        }
        if self.ground is not None:
            record["stop"] = _point(self.stop)
            record["L"] = self.L
            record["L_band"] = None if L_band is None else {"short": L_band[0], "long": L_band[1]}
        return record

    def row(self) -> dict:
        """:meth:`values` flat, for tables and CSV."""
        record = self.values()
        band = record.pop("band") or {"low": None, "high": None}
        record.update(band_low=band["low"], band_high=band["high"])
        if self.ground is not None:
            stop, L_band = record.pop("stop"), record.pop("L_band") or {"short": None, "long": None}
            record.update(stop_x=stop["x"], stop_z=stop["z"], L_short=L_band["short"], L_long=L_band["long"])
        return record


@dataclass(frozen=True)
class EmpiricalRunout:
    """The volume relations at one volume, with the model's run of a case beside them if given."""

    volume: float  #: [m³]
    movement: str  #: type of movement of Corominas' relations, or "all"
    relations: tuple[RelationRunout, ...]  #: Scheidegger's first
    result: Result | None = None  #: the model's run of the case

    @property
    def scheidegger_H_over_L(self) -> float:
        return self.relations[0].H_over_L

    def _model(self) -> dict:
        result = self.result
        ratio = result.H_over_L
        return {
            "motion": result.motion,
            "H_over_L": ratio,
            "travel_angle_deg": None if ratio is None else math.degrees(math.atan(ratio)),
            "H": result.H,
            "L": result.L,
            "stop": _point(result.stop),
        }

    def values(self) -> dict:
        """The record of ``runout empirical --format json``: SI units, ``inf`` kept as a float."""
        record = {
            "name": None if self.result is None else self.result.case.name,
            "volume": self.volume,
            "movement": self.movement,
            "scheidegger_H_over_L": self.scheidegger_H_over_L,
            "relations": [relation.values() for relation in self.relations],
        }
        if self.result is not None:
            record["release"] = _point(self.result.release)
            record["model"] = self._model()
        return record

    def to_dict(self) -> dict:
        record = self.values()
        record["relations"] = [json_ready(relation) for relation in record["relations"]]
        return json_ready(record)

    def rows(self) -> list[dict]:
        """One flat row per relation, and one for the model's run if there is one."""
        common = {"name": None if self.result is None else self.result.case.name, "volume": self.volume}
        if self.result is None:
            return [{**common, **relation.row()} for relation in self.relations]
        rows = [{**common, **relation.row(), "motion": None} for relation in self.relations]
        model = self._model()
        stop = model["stop"] or {"x": None, "z": None}
        rows.append({**dict.fromkeys(rows[0]), **common, "relation": "model (sliding block)",
                     "H_over_L": model["H_over_L"], "travel_angle_deg": model["travel_angle_deg"], "L": model["L"],
                     "stop_x": stop["x"], "stop_z": stop["z"], "motion": model["motion"]})  # fmt: skip
        return rows


def empirical_runout(volume: float, movement: str = "all", result: Result | None = None) -> EmpiricalRunout:
    """H/L of Scheidegger's and Corominas' relations (``movement``: rockfall, slide, debris-flow,
    earthflow or all) for ``volume`` [m³]; with a model ``result`` (``runout.simulate``), where each
    relation stops the mass on that case's slope, beside the model's stop."""
    volume = float(check_volume(volume))
    ground = None if result is None else ground_line(result.case.problem.track)
    relations = tuple(RelationRunout(relation, volume, ground) for relation in volume_relations(movement))
    return EmpiricalRunout(volume, movement, relations, result)


@dataclass(frozen=True)
class AlphaBetaRunout:
    """The α–β model on the ground of one case, from its release."""

    case: Case
    model: AlphaBeta

    def values(self) -> dict:
        model, calibration = self.model, self.model.calibration
        return {
            "name": self.case.name,
            "top": _point(model.top),
            "beta_deg": math.degrees(model.beta),
            "beta_point": _point(model.beta_point),
            "z_second_derivative": model.z_second_derivative,
            "H0": model.fit_drop,
            "alpha_deg": math.degrees(model.alpha),
            "alpha_sd_deg": math.degrees(model.alpha_sd),
            "alpha_point": _point(model.reach(0)),
            "alpha_minus_sd_point": _point(model.reach(-1)),
            "alpha_plus_sd_point": _point(model.reach(+1)),
            "calibration": {"k1": calibration.k1, "k2": calibration.k2, "k3": calibration.k3,
                            "k4": calibration.k4, "sd": calibration.sd},
        }  # fmt: skip

    def to_dict(self) -> dict:
        return json_ready(self.values())


def alpha_beta(case: Case, calibration: Calibration = STANDARD) -> AlphaBetaRunout:
    """The α–β model (Lied & Bakkehøi) on the ground of ``case``, the release as the top of the path.

    Raises ValueError where the path has no β point (nowhere steeper than 10°).
    """
    return AlphaBetaRunout(case, alpha_beta_model(ground_line(case.problem.track), calibration))
