"""docs/extending.md runs as written: its python blocks in order, in one namespace, each assert a check.

The doc registers a track family and a basal law in the global registries; the test puts
them back as they were, so that no other test sees them.
"""

import re
from pathlib import Path

import pytest

from runout.cases import schema
from runout.physics import registry

DOC = Path(__file__).resolve().parent.parent / "docs" / "extending.md"
REGISTRIES = (schema.KINDS, schema.LAWS, registry.FAMILIES, registry.LAWS)


def blocks(text: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```$", text, re.S | re.M)


@pytest.fixture
def registries():
    """The registries as they were before the test, whatever it added."""
    saved = [dict(entries) for entries in REGISTRIES]
    yield
    for entries, before in zip(REGISTRIES, saved):
        entries.clear()
        entries.update(before)


def test_the_extending_guide_runs_as_written(registries, tmp_path, monkeypatch, capsys):
    text = DOC.read_text()
    code = blocks(text)
    assert len(code) == text.count("```python")  # every block found: none left out by a broken fence
    monkeypatch.chdir(tmp_path)  # the figures it writes
    namespace = {"__name__": "extending"}
    for number, block in enumerate(code, start=1):
        exec(compile(block, f"{DOC.name}, python block {number}", "exec"), namespace)
    printed = capsys.readouterr().out.splitlines()
    assert printed == re.findall(r"It prints `(.*?)`", text)  # the prose states what the code prints
    assert sorted(path.name for path in tmp_path.glob("*.png")) == sorted(
        f"{stem}-{kind}.png" for stem, kinds in (("arc", "history sweep-mu study"), ("rate", "history sweep study"))
        for kind in kinds.split()
    )  # fmt: skip
    assert "arc" in schema.KINDS and "rate" in schema.LAWS  # it registered them (the fixture takes them out)


def test_the_registries_are_as_the_package_makes_them():
    """After the guide's test (in any order), only the package's own families and laws are registered."""
    assert list(schema.KINDS) == ["spiral", "circle", "polar", "survey", "plane", "profile", "dem"]
    assert list(schema.LAWS) == ["Coulomb", "Voellmy"]
    assert [entry.name for entry in registry.FAMILIES.values()] == ["spiral", "plane", "profile"]
    assert [entry.name for entry in registry.LAWS.values()] == ["coulomb", "voellmy"]
