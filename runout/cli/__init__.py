"""Command-line interface: ``runout simulate``, ``sweep-mu`` and ``fit-spiral``.

Each command's module is imported only when that command runs (a shell loop calls
``runout`` thousands of times, so startup counts).
"""

from __future__ import annotations

import importlib
import os
import sys

import click

from .. import __version__

COMMANDS = {
    "simulate": "runout.cli.simulate:simulate",
    "sweep-mu": "runout.cli.sweep:sweep_mu",
    "sweep": "runout.cli.parameter:sweep",
    "fit-spiral": "runout.cli.fit:fit_spiral",
    "validate": "runout.cli.validate:validate",
    "empirical": "runout.cli.empirical:empirical",
    "alpha-beta": "runout.cli.empirical:alpha_beta",
    "back-analyse": "runout.cli.backanalyse:back_analyse_command",
    "probabilistic": "runout.cli.probabilistic:probabilistic",
    "profile": "runout.cli.profile:profile",
}


def _set_debug(ctx, param, value):
    if value:
        ctx.ensure_object(dict)["debug"] = True


#: ``--debug`` is accepted after the subcommand too (``runout simulate x.yaml --debug``).
DEBUG_OPTION = click.Option(
    ["--debug"],
    is_flag=True,
    expose_value=False,
    callback=_set_debug,
    help="Show Python tracebacks of internal errors.",
)


def _discard_standard_output() -> None:
    """After a broken pipe: what is still buffered goes to the null device, not to a closed pipe."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):  # no file descriptor (a test's captured output)
        pass


class LazyGroup(click.Group):
    """A group whose subcommands are imported on first use (click's lazy-loading pattern)."""

    def list_commands(self, ctx):
        return list(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        module, attribute = COMMANDS[name].split(":")
        command = getattr(importlib.import_module(module), attribute)
        if DEBUG_OPTION not in command.params:
            command.params.append(DEBUG_OPTION)
        return command

    def invoke(self, ctx):
        """No Python traceback for the user: an unexpected error is one line (``--debug`` shows it).

        A reader that stops early (``runout simulate ... | head -1``) ends the run quietly: status 0,
        or 1 if an error line was written before (a case invalid).
        """
        try:
            return super().invoke(ctx)
        except (click.exceptions.ClickException, click.exceptions.Exit, click.exceptions.Abort):
            raise
        except BrokenPipeError:
            _discard_standard_output()
            ctx.exit(1 if (ctx.obj or {}).get("errors") else 0)
        except Exception as error:
            if (ctx.obj or {}).get("debug"):
                raise
            click.echo(
                f"error: internal error ({type(error).__name__}: {error}); rerun with --debug and report it", err=True
            )
            ctx.exit(1)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="runout")
@click.option("--debug", is_flag=True, help="Show Python tracebacks of internal errors.")
@click.pass_context
def main(ctx, debug):
    """Run-out of rock falls and landslides: Vardoulakis' sliding block (LARAM 2008).

    A lumped mass slides with Coulomb or Voellmy friction down a log-spiral, a plane, a
    surveyed ground profile or a path on a DEM; the normal force is amplified by the
    ground's curvature. On a profile the block moves both ways, lifts off and flies.
    """
    ctx.obj = {"debug": debug}
