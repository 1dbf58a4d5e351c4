"""Case files named on the command line: paths, quoted globs, ``-`` for standard input."""

from __future__ import annotations

import glob
import os

import click

from ..cases import CaseError, read_cases
from .output import EXIT_INVALID, EXIT_OK


def expand(paths) -> list[str]:
    """Paths in order; a pattern the shell left alone (quoted) is expanded here."""
    expanded = []
    for path in paths:
        matches = sorted(glob.glob(path)) if path != "-" and not os.path.exists(path) and glob.has_magic(path) else []
        expanded.extend(matches or [path])
    return expanded


def valid_cases(paths, report):
    """Valid cases of all files in order; each invalid one goes to ``report(error)``."""
    for path in expand(paths):
        for item in read_cases(path):
            if isinstance(item, CaseError):
                report(item)
            else:
                yield item


class Errors:
    """Invalid cases of one call: each one line on standard error; the exit status at the end."""

    def __init__(self):
        self.count = 0

    def report(self, error) -> None:
        click.echo(f"error: {error}", err=True)
        self.count += 1

    @property
    def exit_status(self) -> int:
        return EXIT_INVALID if self.count else EXIT_OK
