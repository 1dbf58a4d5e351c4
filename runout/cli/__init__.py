"""Command-line interface: ``runout simulate``, ``sweep-mu`` and ``fit-spiral``."""

from __future__ import annotations

import click

from .. import __version__
from .fit import fit_spiral
from .simulate import simulate
from .sweep import sweep_mu


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="runout")
def main():
    """Run-out of rock falls and landslides: Vardoulakis' sliding block (LARAM 2008).

    A lumped mass slides with Coulomb friction down a log-spiral (or planar) track
    onto a horizontal flat; the normal force is amplified by the track's curvature.
    """


main.add_command(simulate)
main.add_command(sweep_mu)
main.add_command(fit_spiral)
