"""The two engines on a servo drive: the agreement table of docs/compiled-engine.md.

For each design of ``tests/test_compiled_servo.py`` (DESIGNS: the ideal motor, LOSSY and the
current limit at rtol 1e-12, a joint held by its Coulomb friction, an inductance) it runs six
leaps on the compiled engine and on the reference and prints, as the docs' Markdown table,
the number of events, the largest difference in event time, position (m and rad) and speed
(m/s and rad/s) over them (the test's ``event_differences``), and in dy per leap.

Usage::

    .venv/bin/python tools/servo_agreement.py
"""

from __future__ import annotations

import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))

from test_compiled_servo import DESIGNS, LEAPS, event_differences  # noqa: E402

from dynaclimb.analysis import metrics  # noqa: E402
from dynaclimb.simulation import simulate  # noqa: E402

LABELS = {"ideal": "ideal motor", "lossy": "`LOSSY`, rtol 1e-12", "held": "held joint",
          "inductance": "inductance", "current_limit": "current limit, rtol 1e-12"}
"""The docs' row label of each design."""


def main() -> None:
    print("| design | events | event time | position | speed | dy per leap |")
    print("|---|---|---|---|---|---|")
    for name, make in DESIGNS.items():
        p = make()
        a = simulate(p, leaps=LEAPS, engine="compiled")
        b = simulate(p, leaps=LEAPS, engine="reference")
        dt, dx, dv = event_differences(a, b)
        dy = np.abs(metrics.leap_table(a)["dy"].to_numpy() - metrics.leap_table(b)["dy"].to_numpy())
        print(f"| {LABELS[name]} | {len(a.events)} | {dt:.1e} s | {dx:.1e} | {dv:.1e} m/s "
              f"| {dy.max():.1e} m |")


if __name__ == "__main__":
    main()
