"""MuJoCo beside dynaclimb in an environment: a tapered channel adds no disagreement.

paper-sim with the bob's inertia (I_p = 6.8445e-5, whose MuJoCo dy_leap settles and whose gait
is period-1 in both), 40 leaps.  On the parallel channel, with MuJoCo at the step where its
dy_leap settles to 1 % (``bench_mujoco.converge``), the two engines' per-leap dy differ by
a spread: MuJoCo's soft contact climbs about 2.5 % less, and its per-leap dy scatters about
that.  On a taper (walls straight up to y = 0.05 m, then each leaning outward by 0.01 rad,
exported as boxes by ``mjcf.to_mjcf``), dy grows with the width, by more than a tenth over the
compared leaps; the law: over the same leaps, MuJoCo's per-leap dy differs from dynaclimb's by
no more than that spread.  The spread is measured here, in the same run, not written down.

The measurement is ``benchmarks/bench_environment.py``'s ``taper_check`` (its ``--taper-check``
prints the same numbers leap by leap).  About 20 s on one core.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mujoco", reason="mujoco is not installed (the bench extra)")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import bench_environment as be  # noqa: E402

LEAPS, TRANSIENT, LEAN = 40, 20, 0.01


@pytest.fixture(scope="module")
def check() -> dict:
    return be.taper_check(leaps=LEAPS, transient=TRANSIENT, lean=LEAN, log=lambda message: None)


@pytest.mark.slow
def test_mujoco_settles_and_every_run_completes(check):
    assert check["step"] is not None, f"MuJoCo's dy_leap never settled: {check['searched']}"
    assert check["statuses"] == ("completed",) * 4
    assert check["n"] == LEAPS
    # the spread is a few per cent: the two engines climb alike on the parallel channel
    assert 0 < check["spread"] < 0.1
    assert check["mean_par"] < 0  # MuJoCo's soft contact climbs less


@pytest.mark.slow
def test_the_taper_moves_dy_beyond_the_spread(check):
    """The check is not empty: on the compared leaps the taper changes dynaclimb's dy by
    several times the spread between the engines."""
    window = slice(TRANSIENT, check["n"])
    change = check["dy_tap"][window] / check["dy_par"][window] - 1.0
    assert np.max(change) > 3 * check["spread"]
    assert np.all(np.diff(check["dy_tap"][window]) > 0)  # it climbs faster as the walls part


@pytest.mark.slow
def test_taper_per_leap_dy_within_the_parallel_spread(check):
    rel = check["rel_tap"][TRANSIENT:check["n"]]
    worst = int(np.argmax(np.abs(rel))) + TRANSIENT
    assert check["worst"] <= check["spread"], (
        f"leap {worst}: MuJoCo's dy differs from dynaclimb's by {rel[worst - TRANSIENT]:+.2%} on the "
        f"taper, beyond the parallel channel's spread {check['spread']:.2%} (MuJoCo at "
        f"{check['step']:g} s)")
    assert check["ok"]
