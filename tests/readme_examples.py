"""The README's example outputs: run them, compare them, write them again.

A fenced block without a language is an example output, of one of two kinds:

- a **transcript**: its first line starts with ``$ ``. Each ``$ `` line is a shell command
  (continued on the next lines while a quote is open); the lines after it, up to the next
  ``$ ``, are what it prints, standard output and standard error in the order written;
- the **output of a Python block**: it follows a ```` ```python ```` block, with only blank lines
  between; it is what that script prints.

Other blocks that are no output name their language (``text`` for the layout tree). The
examples run in README order, as a reader would type them, in one folder: the project itself
with ``--update``, else a fresh folder holding a link to the project's ``cases/`` and empty
``docs/`` and ``out/``. ``.venv/bin/`` stands for the folder of the running Python. Each output
line is compared without its trailing blanks; figures are not compared (``--update`` draws
them again, into ``docs/``).

    python tests/readme_examples.py            # check: each block that differs, line and number
    python tests/readme_examples.py --update   # write what the program prints into README.md

``tests/test_readme.py`` runs the check as one test per block.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
NUMBER = re.compile(r"[-−]?(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.\d+)?(?:e[+-]?\d+)?")  # 10,000 is one number


@dataclass
class Example:
    """One example output of the README: where it is, how it is made, what the README shows."""

    line: int  #: the README line of the block's first line (after the fence)
    kind: str  #: "transcript" or "python"
    commands: list[str]  #: the shell commands of a transcript, or the one Python script
    shown: list[list[str]]  #: per command, the lines the README shows
    spans: list[int]  #: per command, the README lines from it to the next (command, output, blank lines)
    printed: list[list[str]] = field(default_factory=list)  #: per command, what the program printed

    @property
    def name(self) -> str:
        first = self.commands[0].splitlines()[0] if self.kind == "transcript" else "the Python block above"
        return f"README.md:{self.line} {first}"

    def text(self, outputs) -> list[str]:
        """The block's lines with ``outputs`` (per command) after its commands."""
        if self.kind == "python":
            return list(outputs[0])
        lines = []
        for number, (command, output) in enumerate(zip(self.commands, outputs)):
            if number and lines[-1]:  # a blank line between one command's output and the next command
                lines.append("")
            lines.extend(f"$ {line}" if index == 0 else line for index, line in enumerate(command.split("\n")))
            lines.extend(output)
        return lines

    def differences(self) -> list[str]:
        """Each line that differs, with the numbers that differ in it; empty if none does."""
        found = []
        for index, (shown, printed) in enumerate(zip(self.shown, self.printed)):
            first_line = self.line + _offset(self, index)
            for number in range(max(len(shown), len(printed))):
                old = shown[number] if number < len(shown) else None
                new = printed[number] if number < len(printed) else None
                if old != new:
                    found.append(_difference(first_line + number, old, new))
        return found


def _offset(example: Example, index: int) -> int:
    """Lines from the block's first to the first output line of command ``index``."""
    if example.kind == "python":
        return 0
    return sum(example.spans[:index]) + example.commands[index].count("\n") + 1


def _difference(line: int, old: str | None, new: str | None) -> str:
    if old is None:
        return f"README.md:{line}: the program prints one more line: {new!r}"
    if new is None:
        return f"README.md:{line}: the program prints no such line; the README shows {old!r}"
    numbers = list(zip(NUMBER.findall(old), NUMBER.findall(new)))
    changed = [f"{a} → {b}" for a, b in numbers if a != b]
    same_shape = NUMBER.sub("#", old).split() == NUMBER.sub("#", new).split()
    if changed and same_shape:
        return f"README.md:{line}: numbers {', '.join(changed)}  (in: {old.strip()[:70]!r})"
    return f"README.md:{line}:\n    README:  {old!r}\n    program: {new!r}"


def _complete(command: str) -> bool:
    try:
        shlex.split(command)
    except ValueError:  # no closing quotation: the command goes on on the next line
        return False
    return True


def _transcript(lines: list[str]) -> tuple[list[str], list[list[str]], list[int]]:
    commands, shown, spans, index = [], [], [], 0
    while index < len(lines):
        start, command = index, lines[index][2:]
        index += 1
        while not _complete(command) and index < len(lines):
            command += "\n" + lines[index]
            index += 1
        output = []
        while index < len(lines) and not lines[index].startswith("$ "):
            output.append(lines[index].rstrip())
            index += 1
        commands.append(command)
        shown.append(_trimmed(output))
        spans.append(index - start)
    return commands, shown, spans


def _trimmed(lines: list[str]) -> list[str]:
    lines = [line.rstrip() for line in lines]
    while lines and not lines[-1]:
        lines.pop()
    return lines


def blocks(text: str):
    """Every fenced block: ``(first line number, language, lines)``."""
    lines, found, index = text.split("\n"), [], 0
    while index < len(lines):
        if lines[index].startswith("```"):
            language, start, index = lines[index][3:].strip(), index + 1, index + 1
            while not lines[index].startswith("```"):
                index += 1
            found.append((start + 1, language, lines[start:index]))
        index += 1
    return found


def examples(text: str | None = None) -> list[Example]:
    """The README's example outputs, in order."""
    text = README.read_text() if text is None else text
    found, previous, lines = [], None, text.split("\n")
    for line, language, body in blocks(text):
        if language == "" and body and body[0].startswith("$ "):
            found.append(Example(line, "transcript", *_transcript(body)))
        elif language == "" and previous is not None and previous[1] == "python":
            between = lines[previous[0] - 1 + len(previous[2]) + 1 : line - 2]
            if all(not other.strip() for other in between):
                found.append(Example(line, "python", ["\n".join(previous[2])], [_trimmed(body)], [len(body)]))
        previous = (line, language, body)
    return found


def unchecked(text: str | None = None) -> list[int]:
    """Lines of plain blocks that are no example this module checks (they should name a language)."""
    text = README.read_text() if text is None else text
    checked = {example.line for example in examples(text)}
    return [line for line, language, _ in blocks(text) if language == "" and line not in checked]


def _local(command: str) -> str:
    """``.venv/bin/X`` as the X beside the running Python."""
    return re.sub(r"(?<![\w/.])\.venv/bin/", str(Path(sys.executable).parent) + "/", command)


def _run_one(example: Example, folder: Path) -> None:
    environment = {**os.environ, "PYTHONUNBUFFERED": "1", "NO_COLOR": "1"}  # unbuffered: in the order written
    example.printed = []
    for command in example.commands:
        if example.kind == "python":
            arguments = {"args": [sys.executable, "-c", command]}
        else:
            arguments = {"args": _local(command), "shell": True, "executable": "/bin/bash"}
        process = subprocess.run(**arguments, cwd=folder, env=environment, stdout=subprocess.PIPE,
                                 stderr=subprocess.STDOUT, text=True, timeout=600)  # fmt: skip
        example.printed.append(_trimmed(process.stdout.split("\n")))


def run(found: list[Example], folder: Path, workers: int = 2) -> None:
    """Run every example in ``folder``; fills each ``printed``. The examples that use ``out/``
    run one after the other in README order (one may read what another wrote); the others
    beside them, ``workers`` at a time."""
    from concurrent.futures import ThreadPoolExecutor

    shared = [example for example in found if "out/" in "".join(example.commands)]
    alone = [example for example in found if example not in shared]

    def in_order():
        for example in shared:
            _run_one(example, folder)

    with ThreadPoolExecutor(workers) as pool:
        tasks = [pool.submit(in_order)] + [pool.submit(_run_one, example, folder) for example in alone]
        for task in tasks:
            task.result()


def fresh_folder(base: Path) -> Path:
    """A folder as a reader's clone has it for the examples: the cases, empty docs/ and out/."""
    (base / "cases").symlink_to(ROOT / "cases", target_is_directory=True)
    (base / "docs").mkdir()
    (base / "out").mkdir()
    return base


def update() -> int:
    """Write what the program prints into README.md (run in the project: figures too)."""
    text = README.read_text()
    found = examples(text)
    (ROOT / "out").mkdir(exist_ok=True)
    run(found, ROOT)
    lines = text.split("\n")
    for example in reversed(found):  # from the end: the line numbers before stay right
        end = example.line - 1
        while not lines[end].startswith("```"):
            end += 1
        lines[example.line - 1 : end] = example.text(example.printed)
    README.write_text("\n".join(lines))
    changed = sum(bool(example.differences()) for example in found)
    print(f"README.md: {len(found)} example outputs written, {changed} of them changed")
    return 0


def check() -> int:
    found = examples()
    with tempfile.TemporaryDirectory() as folder:
        run(found, fresh_folder(Path(folder)))
    failures = [example for example in found if example.differences()]
    for example in failures:
        print(f"{example.name}\n  " + "\n  ".join(example.differences()))
    print(f"README.md: {len(found) - len(failures)} of {len(found)} example outputs as shown")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(update() if sys.argv[1:] == ["--update"] else check())
