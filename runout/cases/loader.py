"""Case files as YAML documents: libyaml's C loader, YAML 1.2 numbers, each key once, where a problem is."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import yaml

from .checks import Invalid


class CaseLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # libyaml's C parser where available
    """Safe loader for case files: YAML 1.2 numbers, and each key once in a mapping.

    YAML 1.1 (PyYAML's default) wants a sign and a dot in the exponent form, so
    ``radius: 1e6`` would otherwise arrive as the string "1e6"; and it reads ``1:30`` as a
    base-60 number (90), which here stays the text it looks like. A key given twice in one
    mapping is an error naming it (PyYAML would keep the last).
    """

    def construct_document(self, node):
        check_unique_keys(node, "")
        return super().construct_document(node)


#: YAML 1.1's integers and floats (PyYAML's resolvers) without the base-60 forms such as ``1:30``,
#: and with YAML 1.2's exponent form ``1e6``.
_NUMBERS = {
    "tag:yaml.org,2002:int": (
        r"^(?:[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+)$",
        "-+0123456789",
    ),
    "tag:yaml.org,2002:float": (
        r"^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+][0-9]+)?|\.[0-9_]+(?:[eE][-+][0-9]+)?"
        r"|[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)[eE][-+]?[0-9]+"
        r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$",
        "-+0123456789.",
    ),
}


CaseLoader.yaml_implicit_resolvers = {
    first: [(tag, pattern) for tag, pattern in resolvers if tag not in _NUMBERS]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}


for _tag, (_pattern, _first) in _NUMBERS.items():
    CaseLoader.add_implicit_resolver(_tag, re.compile(_pattern), list(_first))


def position(mark) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}"


def check_unique_keys(node, where: str, seen=None) -> None:
    """Raise :class:`Invalid` naming the first key given twice in a mapping of ``node``'s tree."""
    seen = set() if seen is None else seen
    if id(node) in seen:  # an alias: checked where it was anchored
        return
    seen.add(id(node))
    if isinstance(node, yaml.MappingNode):
        first_given = {}  # key: where it was first given
        for key, value in node.value:
            name = key.value if isinstance(key, yaml.ScalarNode) else None
            path = f"{where}.{name}".lstrip(".")
            if name is not None and name != "<<":
                if name in first_given:
                    raise Invalid(
                        path,
                        f"given twice, at {first_given[name]} and at {position(key.start_mark)}:"
                        " each key may appear once in a mapping",
                    )
                first_given[name] = position(key.start_mark)
            check_unique_keys(value, path, seen)
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            check_unique_keys(item, f"{where}[{index}]", seen)


def read_text(path: str) -> str:
    """The file's text; raises :class:`Invalid` if it cannot be read or is no text."""
    try:
        raw = sys.stdin.buffer.read() if path == "-" else Path(path).read_bytes()
    except OSError as error:
        raise Invalid("", f"cannot read: {error.strerror or error}") from None
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        raise Invalid("", "not a text file (expected UTF-8 YAML)") from None


def parse_documents(text: str, first_line: int = 0) -> tuple[list, str | None]:
    """The file's documents (None for an empty one, an :class:`Invalid` for one with a key
    given twice or a YAML syntax error) and, on a syntax error the rest of the file cannot
    recover from, the reason. After a syntax error reading resumes at the next ``---`` line,
    so that one broken document costs only itself; ``first_line`` numbers the lines of a rest."""
    loader, documents = CaseLoader(text), []
    try:
        while loader.check_node():
            node = loader.get_node()
            try:
                documents.append(loader.construct_document(node))
            except Invalid as error:
                documents.append(error)
    except yaml.YAMLError as error:
        mark = getattr(error, "problem_mark", None)
        lines = text.splitlines(keepends=True)
        after = (
            next((n for n in range(mark.line + 1, len(lines)) if lines[n].startswith("---")), None) if mark else None
        )
        if after is None:
            return documents, yaml_problem(error, text, first_line)
        documents.append(Invalid("", f"malformed YAML: {yaml_problem(error, text, first_line)}"))
        rest, failure = parse_documents("".join(lines[after:]), first_line + after)
        return documents + rest, failure
    finally:
        loader.dispose()
    return documents, None


def yaml_problem(error: yaml.YAMLError, text: str, first_line: int = 0) -> str:
    """What the YAML parser found wrong, and where (lines counted from ``first_line``)."""
    mark = getattr(error, "problem_mark", None)
    problem = getattr(error, "problem", None) or str(error).splitlines()[0]
    if mark is None:
        return problem
    lines = text.splitlines()
    line = lines[mark.line] if mark.line < len(lines) else ""
    if "\t" in line[: mark.column + 1] and not line[: mark.column].strip():
        problem = "a tab in the indentation: YAML indents with spaces only, tabs are not allowed"
    return f"{problem} (line {first_line + mark.line + 1}, column {mark.column + 1})"
