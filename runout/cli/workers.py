"""``--workers N`` and ``--dask ADDRESS``: where the runs of a command go (:mod:`runout.distributed`)."""

from __future__ import annotations

import contextlib
import functools
import os

import click
from click.core import ParameterSource

#: The scheduler a command uses when neither option is given.
ENVIRONMENT = "RUNOUT_DASK"


class WorkersUnavailable(click.ClickException):
    """The workers asked for cannot be had (no Dask, no scheduler): a usage error, one line."""

    exit_code = 2


def worker_options(command):
    """``--workers`` and ``--dask`` (or ``RUNOUT_DASK``); the command is called with ``client``, a
    function that gives the Dask client (started, or connected to, when first called; None: this
    process), which is closed, its local workers ended, when the command ends however it ends."""

    @functools.wraps(command)
    def run(*args, workers, dask_address, **kwargs):
        context = click.get_current_context()
        from_environment = context.get_parameter_source("dask_address") is ParameterSource.ENVIRONMENT
        if from_environment and context.get_parameter_source("workers") is ParameterSource.COMMANDLINE:
            dask_address = None  # --workers on the command line says more than the environment
        if dask_address is not None and workers != 1:
            raise click.UsageError("give --workers or --dask, not both")
        with contextlib.ExitStack() as stack:
            return command(*args, client=functools.partial(_client, stack, workers, dask_address, {}), **kwargs)

    run = click.option(
        "--dask",
        "dask_address",
        envvar=ENVIRONMENT,
        metavar="ADDRESS",
        help=f"Run on the Dask scheduler at ADDRESS (tcp://host:8786) [default: ${ENVIRONMENT}, if set].",
    )(run)
    return click.option(
        "--workers",
        type=click.IntRange(1),
        default=1,
        show_default=True,
        help="Run in N local worker processes (Dask; the results are the same whatever runs them).",
    )(run)


def _client(stack: contextlib.ExitStack, workers: int, address: str | None, started: dict):
    """The client of the command (None for this process), made on the first call and kept in ``started``."""
    if address is None and workers == 1:
        return None
    if "client" not in started:
        from ..distributed import DaskUnavailable, SchedulerUnreachable, connect, local_client

        option = f"--workers {workers}" if address is None else "--dask"
        if address is None and workers > (cores := _cores()):
            click.echo(f"note: {option}: this machine has {cores} cores, and runs a worker on each", err=True)
            workers = cores
        try:
            started["client"] = stack.enter_context(local_client(workers) if address is None else connect(address))
        except (DaskUnavailable, SchedulerUnreachable) as error:
            raise WorkersUnavailable(f"{option}: {error}") from None
    return started["client"]


def _cores() -> int:
    """The cores this process may run on (at least 1)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
