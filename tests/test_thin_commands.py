"""The commands are thin: they parse options, call the library and print; the physics is the library's."""

import ast
from pathlib import Path

import pytest

CLI = Path(__file__).resolve().parent.parent / "runout" / "cli"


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
