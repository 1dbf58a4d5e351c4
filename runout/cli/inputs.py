"""Case files named on the command line: paths, quoted globs, ``-`` for standard input."""

from __future__ import annotations

import glob
import os
import sys

import click

from ..api import SimulationError
from ..cases import Case, CaseError, iter_cases
from .output import EXIT_INVALID, EXIT_OK, say


def expand(paths) -> list[str]:
    """Paths in order; a pattern the shell left alone (quoted) is expanded here."""
    expanded = []
    for path in paths:
        matches = sorted(glob.glob(path)) if path != "-" and not os.path.exists(path) and glob.has_magic(path) else []
        expanded.extend(matches or [path])
    return expanded


def _read(paths, defaults=None):
    """Cases and errors of all files in order (``defaults``: see :func:`~runout.cases.iter_cases`)."""
    for path in expand(paths):
        if path == "-" and sys.stdin.isatty():  # a person at the keyboard, not a pipe: say what it waits for
            click.echo("reading cases from standard input; end with Ctrl-D", err=True)
        for item in iter_cases(path, defaults):
            if isinstance(item, Case):
                for warning in item.warnings:
                    say(f"warning: {item.source}: document {item.document}: {warning}")
            yield item


def valid_cases(paths, report, defaults=None, flows: bool = False):
    """Valid cases of all files in order, as they are read; each invalid one goes to ``report(error)``,
    and so does a flow-slide unless ``flows`` (most commands reading cases this way do not run one yet)."""
    for item in _read(paths, defaults):
        if isinstance(item, CaseError):
            report(item)
        elif not flows and item.model != "block":
            report(not_for_flows(item))
        else:
            yield item


def not_for_flows(case: Case) -> CaseError:
    """The error of a ``model: flow`` case given to a command that runs only the block."""
    command = click.get_current_context(silent=True)
    name = f"runout {command.info_name}" if command is not None else "this command"
    message = (
        f"{name} is not yet for model: flow (runout simulate, sweep, back-analyse, probabilistic and validate are)"
    )
    return CaseError(case.source, case.document, "model", message)


def numbered_cases(paths, report, defaults=None, flows: bool = True) -> tuple[list[tuple[int, Case]], int]:
    """Every valid case of the files, with its number among all cases read (from 1; an invalid
    case keeps its number, so that FILE-3.png is the third case), and how many were read.
    Each invalid case goes to ``report(error)``; a file that cannot be read is no case."""
    numbered, count = [], 0
    for item in _read(paths, defaults):
        if isinstance(item, Case) or item.document is not None:
            count += 1
        if isinstance(item, CaseError):
            report(item)
        elif not flows and item.model != "block":
            report(not_for_flows(item))
        else:
            numbered.append((count, item))
    return numbered, count


def where(case) -> str:
    """Where a case comes from, as error messages begin: ``FILE: document N``."""
    return f"{case.source}: document {case.document}" if case.document else case.source


def reported(context) -> None:
    """Count an error line in the call's options (``ctx.obj``): the exit status of a call its
    reader stops early (a broken pipe) says that it has had one."""
    if context is not None and isinstance(context.obj, dict):
        context.obj["errors"] = context.obj.get("errors", 0) + 1


class Errors:
    """Invalid cases of one call: each one line on standard error; the exit status at the end.

    With ``debug``, a case that tripped a bug raises it instead, with its traceback.
    """

    def __init__(self, debug: bool = False):
        self.count, self.debug = 0, debug

    def report(self, error, context: str = "") -> None:
        """One error: a :class:`CaseError` or :class:`SimulationError` (either may have tripped a
        bug), or any other exception or text. ``context`` (such as the value of a sweep) follows
        the message in parentheses."""
        internal = isinstance(error, (CaseError, SimulationError)) and error.internal
        if internal and self.debug and error.__cause__ is not None:
            raise error.__cause__
        context = f" ({context})" if context else ""
        hint = "; rerun with --debug and report it" if internal else ""
        say(f"error: {error}{context}{hint}")
        self.count += 1
        reported(click.get_current_context(silent=True))

    @property
    def exit_status(self) -> int:
        return EXIT_INVALID if self.count else EXIT_OK
