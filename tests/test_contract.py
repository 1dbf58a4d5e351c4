"""docs/contract.md: the contract (case keys, result keys, exit codes) inside the project (issue 24)."""

import re
from pathlib import Path

import click
import pytest

import runout
from runout.cli import main

ROOT = Path(__file__).resolve().parent.parent
CONTRACT = (ROOT / "docs" / "contract.md").read_text()
PROFILE = {"points": [[0, 100], [50, 70], [100, 50], [150, 45], [200, 44]]}


def test_the_readme_links_the_contract_and_nothing_outside_the_project():
    readme = (ROOT / "README.md").read_text()
    assert "(docs/contract.md)" in readme
    assert "../shared" not in readme and "SPEC.md" not in readme
    for name in re.findall(r"\]\(([^)#]+)", readme):  # every relative link names a file of the project
        if not name.startswith("http"):
            assert (ROOT / name).exists(), name


@pytest.mark.parametrize(
    "section", ["### 2.1 Case files", "### 2.2 Commands", "### 3.3 Case keys", "### 3.4 Result keys",
                "### 3.5 Commands", "### 4.2 Case keys", "### 4.3 Result keys", "## 5. Many runs"],
)  # fmt: skip
def test_the_contract_has_the_sections_the_code_cites(section):
    assert section in CONTRACT


def test_the_contract_has_every_key_of_a_record():
    record = runout.simulate(runout.read_cases(str(ROOT / "cases" / "profile-counter-slope.yaml"))[0]).to_dict()
    for key in ("name", "regime", "released", "reached_foot", "v_foot", "v_max", "t_foot", "s_curve", "s_flat",
                "unbounded", "H", "L", "H_over_L", "travel_angle_deg", "peak_amplification", "peak_N_over_W",
                "transition_slope_deg", "stop", "method", "law", "curvature", "past_foot", "reversals", "flights",
                "ran_past_profile", "smoothing_rms"):  # fmt: skip
        assert key in record, key
        assert f"`{key}`" in CONTRACT, key


def _unknown_key(document) -> bool:
    try:
        runout.case_from_dict(document)
    except runout.CaseError as error:
        return "unknown key" in error.message
    return False


def _not_built():
    """Each part of the contract the list "Not built yet" names, and whether the code lacks it."""
    from runout.probabilistic import QUANTITIES
    from runout.results import template

    base = {"release": {"x": 10.0}, "friction": {"mu": 0.3}}
    context = click.Context(main)
    options = {option for parameter in main.get_command(context, "simulate").params for option in parameter.opts}
    return {
        "`track.profile.reading`": _unknown_key({**base, "track": {"profile": {**PROFILE, "reading": "polyline"}}}),
        "the result key `reach`": "reach" not in template().values(),
        "`reach_x` statistics": "reach_x" not in QUANTITIES,
        "`model: flow`": _unknown_key({**base, "track": {"profile": PROFILE}, "model": "flow"}),
        "`--workers`": "--workers" not in options,
    }


@pytest.mark.parametrize("part", list(_not_built()))
def test_what_the_contract_says_is_not_built_yet_is_not_built_and_the_rest_is(part):
    """When a part lands, take it off the list at the top of docs/contract.md (and this test's)."""
    listed = CONTRACT.split("**Not built yet")[1].split("\n## ")[0]
    missing = _not_built()[part]
    assert (part in listed) == missing, f"{part}: {'not built, list it' if missing else 'built now: unlist it'}"
