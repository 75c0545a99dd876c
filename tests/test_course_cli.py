"""``dynaclimb course``: a parameter file with a seeded course, and its refusals.

* end to end, the command writes a TOML that ``load_toml`` (and so ``simulate --config``)
  reads: the preset's sections, the course as ``[environment]``, a name saying so; and
  ``simulate --config`` on it reports the environment and the pendulum's crossing;
* a bad ``--kind`` or ``--tier`` is one line on stderr, exit code 2;
* an ``--out`` that cannot be written is refused before the course is drawn.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import dynaclimb
from dynaclimb import params as P
from dynaclimb.cli import _run
from dynaclimb.environment import courses

SRC = str(Path(dynaclimb.__file__).parents[1])


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "dynaclimb.cli", *args], capture_output=True,
                          text=True, timeout=300, env={**os.environ, "PYTHONPATH": SRC})


def one_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in stderr, stderr
    return lines[0]


def test_the_command_writes_a_parameter_file_that_loads(tmp_path):
    out = tmp_path / "c.toml"
    proc = cli("course", "--kind", "taper", "--tier", "moderate", "--seed", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    assert f"wrote {out}" in proc.stderr and proc.stdout == ""
    p = P.load_toml(out)
    sim = P.preset("paper-sim")
    assert p.environment == courses.course("taper", "moderate", 1)
    assert p.name == "paper-sim, modified: environment=taper-moderate-s1"
    assert p.replace(environment=None) == sim  # the preset's sections, unchanged
    # what `simulate --config` does with it: the preset, then the file
    assert P.load_toml(out, base=P.preset("paper-experiment")) == p
    shown = cli("params", "--config", str(out))
    assert shown.returncode == 0 and "[environment]" in shown.stdout


def test_course_then_simulate_end_to_end(tmp_path):
    """The command line a user types: a course, then a run on it, as JSON that names the
    environment and measures how far the pendulum passes beyond the walls."""
    out = tmp_path / "c.toml"
    assert cli("course", "--kind", "taper", "--tier", "moderate", "--seed", "1", "--out",
               str(out)).returncode == 0
    proc = cli("simulate", "--config", str(out), "--leaps", "6", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["environment"] == "taper-moderate-s1"
    crossing = data["pendulum_crossing"]
    assert set(crossing) >= {"bob_crossings", "bob_wall_depth"} and crossing["bob_wall_depth"] >= 0.0


def test_the_course_follows_the_presets_channel(tmp_path):
    out = tmp_path / "deep" / "er" / "e.toml"  # missing directories are made, as for every --out
    assert _run(["course", "--kind", "steps", "--tier", "hard", "--seed", "3", "--length", "0.5",
                 "--preset", "paper-experiment", "--set", "A=0.25", "--out", str(out)]) == 0
    p = P.load_toml(out)
    assert p.environment == courses.course("steps", "hard", 3, 0.5, d=0.06)
    assert p.environment.name == "steps-hard-s3-0.5m-d0.06"
    assert p.drive.A == 0.25 and p.channel.d == 0.06
    assert p.name.startswith("paper-experiment, modified: A=0.25")


def test_the_course_goes_to_stdout(capsys):
    assert _run(["course", "--kind", "pegs", "--tier", "easy", "--out", "-"]) == 0
    text = capsys.readouterr().out
    assert text == P.dumps_toml(P.preset("paper-sim").replace(
        environment=courses.course("pegs", "easy", 0)))


@pytest.mark.parametrize("args, needle", [
    (["--kind", "tapr", "--tier", "easy"], "error: --kind 'tapr' is not known; allowed: taper, "
                                           "steps, pegs, tilt, mixed"),
    (["--kind", "taper", "--tier", "brutal"], "error: --tier 'brutal' is not known; allowed: "
                                              "easy, moderate, hard"),
    (["--tier", "easy"], "error: --kind: missing; allowed: taper, steps, pegs, tilt, mixed"),
    (["--kind", "taper", "--tier", "easy", "--length", "0"], "error: --length 0 is out of range"),
    (["--kind", "taper", "--tier", "easy", "--seed", "-1"], "error: --seed: "),
    (["--kind", "taper", "--tier", "easy", "--preset", "nope"], "error: unknown preset 'nope'"),
])
def test_bad_arguments_are_one_line_with_exit_code_2(args, needle, tmp_path):
    proc = cli("course", *args, "--out", str(tmp_path / "c.toml"))
    assert proc.returncode == 2
    assert one_line(proc.stderr).startswith(needle)
    assert not (tmp_path / "c.toml").exists()


def test_no_out_is_refused(capsys):
    assert _run(["course", "--kind", "taper", "--tier", "easy"]) == 2
    assert one_line(capsys.readouterr().err).startswith("error: --out: missing")


@pytest.mark.parametrize("where", ["under-a-file", "read-only", "suffix", "directory"])
def test_an_out_that_cannot_be_written_is_refused_before_the_course_is_drawn(
        where, tmp_path, monkeypatch, capsys):
    (tmp_path / "file").write_text("x")
    out = {"under-a-file": tmp_path / "file" / "sub" / "c.toml",  # its directory cannot be made
           "read-only": Path("/proc/nope/c.toml"), "suffix": tmp_path / "c.json",
           "directory": tmp_path}[where]

    def drawn(*args, **kwargs):
        raise AssertionError("the course was drawn before --out was checked")

    monkeypatch.setattr(courses, "course", drawn)
    assert _run(["course", "--kind", "taper", "--tier", "easy", "--out", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"error: --out {str(out)!r}") and "allowed:" in line


def test_list_prints_the_kinds_and_tiers_table():
    proc = cli("course", "--list")
    assert proc.returncode == 0, proc.stderr
    for row in courses.tier_rows():
        for cell in row:
            assert cell in proc.stdout
    for tier in courses.TIERS:
        assert tier in proc.stdout


def test_help_lists_the_command_and_its_options():
    assert "course" in cli("--help").stdout
    text = cli("course", "--help").stdout
    for flag in ("--kind", "--tier", "--seed", "--length", "--out", "--preset", "--list"):
        assert flag in text
    for kind in courses.KINDS:
        assert kind in text
