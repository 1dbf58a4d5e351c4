"""A case that trips the engine fails alone: its batch keeps the other results (issue 15, item 2)."""

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import runout
import runout.models
from runout.cli import main
from runout.physics.curvature import NonFiniteState
from runout.physics.friction import CoulombLanes

CASES = Path(__file__).resolve().parent.parent / "cases"
FRAGILE_MU = 0.123  # the friction coefficient of the case that breaks its batch


def case_with_mu(mu):
    return runout.case_from_dict(
        {"track": {"plane": {"slope_deg": 35, "height": 100}}, "friction": {"mu": mu}}, name=f"mu {mu}"
    )


@pytest.fixture
def fragile_batches(monkeypatch):
    """solve_curvature fails for any batch holding the fragile case, by calling ``failure["raise"]``."""
    real = runout.models.solve_curvature

    def overflow():
        raise FloatingPointError("overflow in the integrator")

    failure = {"raise": overflow}

    def solve(problems, settings):
        if any(problem.friction.mu == FRAGILE_MU for problem in problems):
            failure["raise"]()
        return real(problems, settings)

    monkeypatch.setattr(runout.models, "solve_curvature", solve)
    return failure


def test_a_batch_that_fails_keeps_the_results_of_its_other_cases(fragile_batches):
    results = runout.simulate([case_with_mu(0.2), case_with_mu(FRAGILE_MU), case_with_mu(0.3)], errors="return")
    assert [type(result).__name__ for result in results] == ["Result", "SimulationError", "Result"]
    assert results[1].case.name == f"mu {FRAGILE_MU}"
    assert results[1].internal
    assert results[0].to_dict() == runout.simulate(case_with_mu(0.2)).to_dict()


@pytest.fixture
def fragile_law(monkeypatch):
    """Coulomb's lanes give no number for the fragile case once it moves at y' > 0.05 (as a law
    outside its domain would): the method of curvature cannot go on from there."""
    real = CoulombLanes.resistance

    def resistance(self, normal_over_weight, speed):
        fragile = (self.mu == FRAGILE_MU) & (speed > 0.05)
        return np.where(fragile, np.log(-np.abs(speed)), real(self, normal_over_weight, speed))

    monkeypatch.setattr(CoulombLanes, "resistance", resistance)


def test_a_case_that_gives_non_finite_numbers_fails_alone_in_the_library(fragile_law):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy warning escapes the engine
        results = runout.simulate([case_with_mu(0.2), case_with_mu(FRAGILE_MU), case_with_mu(0.3)], errors="return")
    assert [type(result).__name__ for result in results] == ["Result", "SimulationError", "Result"]
    assert isinstance(results[1].__cause__, NonFiniteState)
    assert not results[1].internal
    assert results[1].reason.startswith("the method of curvature met a non-finite number at τ = ")
    assert results[1].reason.endswith(": the track or the basal law gives no number there")
    assert results[0].to_dict() == runout.simulate(case_with_mu(0.2)).to_dict()
    assert results[2].to_dict() == runout.simulate(case_with_mu(0.3)).to_dict()


def test_a_non_finite_number_in_the_engine_is_one_error_line_for_its_case(fragile_law, tmp_path):
    path = tmp_path / "three.yaml"
    path.write_text(
        "\n---\n".join(
            f"track: {{plane: {{slope_deg: 35, height: 100}}}}\nfriction: {{mu: {mu}}}" for mu in (0.2, FRAGILE_MU, 0.3)
        )
    )
    with warnings.catch_warnings(record=True) as caught:  # as a user runs it: a warning would print
        warnings.simplefilter("always")
        result = CliRunner().invoke(main, ["simulate", str(path), "--format", "jsonl"])
    assert caught == []
    assert result.exit_code == 1
    assert [json.loads(line)["document"] for line in result.stdout.splitlines()] == [1, 3]
    assert result.stderr.startswith(f"error: {path}: document 2: the method of curvature met a non-finite number at")
    assert result.stderr.count("\n") == 1
