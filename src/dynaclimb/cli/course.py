"""``dynaclimb course``: a seeded course written as a parameter file (a thin layer over
:mod:`dynaclimb.environment.courses` and :mod:`dynaclimb.params`; no physics here)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from dynaclimb import params as P
from dynaclimb.cli import outputs
from dynaclimb.cli.app import app, console, status
from dynaclimb.cli.options import ConfigOpt, PresetOpt, SetOpt, _fail, _load
from dynaclimb.environment import courses
from dynaclimb.params import ParameterError

__all__: list[str] = []


def _choice(flag: str, value: Optional[str], allowed: tuple[str, ...]) -> str:
    if value is None:
        raise ParameterError(f"{flag}: missing; allowed: {', '.join(allowed)}; give it, or --list")
    if value not in allowed:
        raise ParameterError(f"{flag} {value!r} is not known; allowed: {', '.join(allowed)}; "
                             "`dynaclimb course --list` shows them")
    return value


@app.command("course")
def course_cmd(kind: Optional[str] = typer.Option(None, "--kind", help="Course kind: "
                                                  f"{', '.join(courses.KINDS)}."),
               tier: Optional[str] = typer.Option(None, "--tier", help="Difficulty tier: "
                                                  f"{', '.join(courses.TIERS)}."),
               seed: int = typer.Option(0, "--seed", min=0, help="Seed of the course's random "
                                        "draw (the same seed gives the same course)."),
               length: float = typer.Option(1.0, "--length", help="Height the course's "
                                            "features fill above y = 0.05 m (m, > 0 and <= "
                                            f"{courses.MAX_LENGTH:g})."),
               out: Optional[Path] = typer.Option(None, "--out", help="Parameter file to write "
                                                  "(.toml, its directory created; '-': "
                                                  "stdout): the parameters, with the course "
                                                  "as their environment table."),
               preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
               set_: Optional[list[str]] = SetOpt,
               list_: bool = typer.Option(False, "--list", help="Print the kinds and tiers "
                                          "table and exit.")) -> None:
    """Write a seeded course (walls and pegs) with the parameters as a TOML file that
    `dynaclimb simulate --config FILE` reads.  The course starts with the plain channel of
    width channel.d up to y = 0.05 m, and its magnitudes scale with channel.d / 0.08 m."""
    if list_:
        table = Table(title="courses: --kind and --tier (lengths at channel.d = 0.08 m; they "
                            "scale with channel.d)")
        for col in ("kind", "feature", *courses.TIERS):
            table.add_column(col)
        for row in courses.tier_rows():
            table.add_row(*row)
        console.print(table)
        return
    try:
        kind = _choice("--kind", kind, courses.KINDS)
        tier = _choice("--tier", tier, courses.TIERS)
        if not 0 < length <= courses.MAX_LENGTH:
            raise ParameterError(f"--length {length:g} is out of range; allowed: > 0 and <= "
                                 f"{courses.MAX_LENGTH:g} m")
        if out is None:
            raise ParameterError("--out: missing; allowed: a .toml path, or '-' for stdout; "
                                 "give it")
        target = outputs.check_file(out, "--out", (".toml",), stdout=True)
        p = _load(preset, config, set_)
        env = courses.course(kind, tier, seed, length, d=p.channel.d)
        p = p.replace(environment=env)
    except ParameterError as exc:
        _fail(str(exc))
    text = P.dumps_toml(p)
    if target is None:
        typer.echo(text, nl=False)
        return
    written = outputs.write_or_fallback(target, lambda path: path.write_text(text), "--out")
    status.print(f"wrote {written} ({env.name}: {len(env.left_wall)} + {len(env.right_wall)} "
                 f"wall vertices, {len(env.pegs)} pegs; parameters {p.name!r})", highlight=False)
