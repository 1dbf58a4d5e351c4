"""Command-line interface: ``runout simulate``, ``sweep-mu`` and ``fit-spiral``.

Each command's module is imported only when that command runs (a shell loop calls
``runout`` thousands of times, so startup counts).
"""

from __future__ import annotations

import importlib

import click

from .. import __version__

COMMANDS = {
    "simulate": "runout.cli.simulate:simulate",
    "sweep-mu": "runout.cli.sweep:sweep_mu",
    "fit-spiral": "runout.cli.fit:fit_spiral",
}


class LazyGroup(click.Group):
    """A group whose subcommands are imported on first use (click's lazy-loading pattern)."""

    def list_commands(self, ctx):
        return list(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        module, attribute = COMMANDS[name].split(":")
        return getattr(importlib.import_module(module), attribute)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="runout")
def main():
    """Run-out of rock falls and landslides: Vardoulakis' sliding block (LARAM 2008).

    A lumped mass slides with Coulomb friction down a log-spiral (or planar) track
    onto a horizontal flat; the normal force is amplified by the track's curvature.
    """
