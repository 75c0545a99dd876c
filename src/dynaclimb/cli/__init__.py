"""The ``dynaclimb`` command line: a thin layer over the library (no physics here).

:mod:`.app` holds the typer app and the console, :mod:`.options` the options every command
shares; each command group is one module that registers its commands on the app:

=================  ==========================================================
module             commands
=================  ==========================================================
:mod:`.run`        ``analytic``, ``simulate``, ``params``
:mod:`.cycles`     ``limit-cycle``, ``stability-map``, ``bifurcation``
:mod:`.sweep`      ``sweep``, ``optimize``
:mod:`.figures`    ``figures``, ``animate``, ``report``
:mod:`.export`     ``export mjcf``
=================  ==========================================================

The command modules import the library inside their commands, so ``dynaclimb --help``
and the commands that draw nothing never load matplotlib or the compiled engine.
"""

from __future__ import annotations

import sys

import typer

# importing a command module registers its commands on the app
from dynaclimb.cli import run, cycles, sweep, figures, export  # noqa: F401  (--help lists them in this order)
from dynaclimb.cli.app import app as typer_app  # not `app`: that is the submodule's name
from dynaclimb.params import ParameterError

__all__ = ["main"]


def main() -> None:
    """Entry point of the ``dynaclimb`` script."""
    try:
        typer_app()
    except ParameterError as exc:  # any validation error that escaped a command
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)
