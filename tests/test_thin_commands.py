"""The commands are thin: they parse options, call the library and print; the physics is the library's."""

import ast
import json
from pathlib import Path

import pytest

import runout
from runout.results import json_ready

ROOT = Path(__file__).resolve().parent.parent
CLI = ROOT / "runout" / "cli"
EXAMPLE2 = str(ROOT / "cases" / "example2-frictional-spiral.yaml")


def _physics_imports(path: Path) -> list[str]:
    """Each import of ``runout.physics`` in the module (absolute or relative, at any depth), as written."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            # inside runout/cli/: level 1 is runout.cli, level 2 is runout
            package = {0: "", 1: "runout.cli", 2: "runout"}[node.level]
            module = ".".join(part for part in (package, node.module) if part)
            imported = [module] + [f"{module}.{alias.name}" for alias in node.names]  # `from .. import physics`
            if any(name.startswith("runout.physics") for name in imported):
                found.append(module)
        elif isinstance(node, ast.Import):
            found += [alias.name for alias in node.names if alias.name.startswith("runout.physics")]
    return found


@pytest.mark.parametrize("path", sorted(CLI.glob("*.py")), ids=lambda path: path.name)
def test_no_command_imports_the_physics(path):
    assert _physics_imports(path) == []


@pytest.mark.parametrize(
    "source",
    [
        "from ..physics.spiral import LogSpiral",
        "from .. import physics",
        "from ..physics import spiral",
        "import runout.physics.history",
        "from runout.physics.empirical import MOVEMENTS",
        "def f():\n    from ..physics.history import TooManyRows\n",
    ],
)
def test_the_check_finds_an_import_of_the_physics(tmp_path, source):
    module = tmp_path / "module.py"
    module.write_text(source)
    assert _physics_imports(module)


def _json(*arguments):
    from click.testing import CliRunner

    from runout.cli import main

    result = CliRunner().invoke(main, [*arguments, "--format", "json"])
    assert result.exit_code == 0, result.stderr
    return json.loads(result.stdout)


@pytest.mark.parametrize("method", ["curvature", "exact"])
def test_sweep_mu_prints_the_library_s_sweep(method):
    case = runout.read_cases(EXAMPLE2)[0]
    swept = runout.sweep_mu(case, [0.1, 0.25, 0.4], method)
    assert _json("sweep-mu", EXAMPLE2, "--mu", "0.1,0.25,0.4", "--method", method) == [
        json_ready(result.sweep_values()) for result in swept
    ]


def test_sweep_prints_the_library_s_sweep():
    case = runout.read_cases(EXAMPLE2)[0]
    swept = runout.sweep(case, "release.v0", [0.0, 5.0])
    rows = _json("sweep", EXAMPLE2, "--param", "release.v0", "--values", "0,5")
    assert [row["L"] for row in rows] == [result.L for result in swept]
