"""The typer app every ``dynaclimb`` command registers on, and the console tables print to."""

from __future__ import annotations

import sys

import typer
from rich.console import Console

__all__ = ["app", "console"]

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Exact hybrid simulation of the dynamic single-actuator climbing robot, "
                       "beside the paper's closed-form model.")
"""The ``dynaclimb`` command; the modules of :mod:`dynaclimb.cli` add its commands."""

console = Console(width=None if sys.stdout.isatty() else 120)
"""Where the tables go (120 columns when the output is not a terminal)."""
