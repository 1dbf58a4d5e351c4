"""A case that trips the engine fails alone: its batch keeps the other results (issue 15, item 2)."""

import json
import warnings
from pathlib import Path

import pytest
from click.testing import CliRunner

import runout
import runout.models
from runout.cli import main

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


def test_a_numpy_warning_in_the_engine_is_one_error_line_for_its_case(fragile_batches, tmp_path):
    def warn():
        warnings.warn("overflow encountered in multiply", RuntimeWarning, stacklevel=1)
        raise AssertionError("the command line must raise the warning as an error")

    fragile_batches["raise"] = warn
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
    assert result.stderr == (
        f"error: {path}: document 2: internal error (RuntimeWarning: overflow encountered in multiply);"
        " rerun with --debug and report it\n"
    )
