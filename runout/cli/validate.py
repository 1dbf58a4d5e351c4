"""``runout validate CASE...``: check case files without computing (for editors and CI)."""

from __future__ import annotations

import click

from ..cases import CaseError, read_cases
from .inputs import expand, report_error
from .output import EXIT_INVALID, EXIT_OK


@click.command()
@click.argument("cases", nargs=-1, required=True)
def validate(cases):
    """Check the cases in CASES without computing them.

    Prints one line per file on standard output (how many cases are valid) and one line
    per invalid case on standard error, as `simulate` does. Exit status: 0 every case is
    valid, 1 some case is not, 2 usage error.
    """
    status = EXIT_OK
    for path in expand(cases):
        valid = invalid = 0
        for item in read_cases(path):
            if isinstance(item, CaseError):
                report_error(item)
                invalid += 1
            else:
                valid += 1
        click.echo(f"{'<stdin>' if path == '-' else path}: {valid} valid, {invalid} invalid")
        if invalid:
            status = EXIT_INVALID
    raise SystemExit(status)
