"""How far the two engines' event times part over a long run on a hard course, beside how far
one engine's part between two tolerances.

The compiled scene engine and the reference take the same steps in another arithmetic order,
so they start apart by round-off; a hard course amplifies any difference. This prints, for
every few events of one run, the kind of event and

* ``engines``: |t_compiled - t_reference| at the paper's tolerances (rtol = 1e-10);
* ``tolerances``: |t(rtol=1e-10) - t(rtol=1e-12)| of the compiled engine alone,

so that the first can be read against the second (docs/compiled-engine.md quotes them).

Usage::

    python tools/scene_drift.py                       # pegs-hard-3404 at mu = 0.3, 40 leaps
    python tools/scene_drift.py --kind mixed --seed 9136 --mu 0 --leaps 20   # mu 0: the preset's
"""

from __future__ import annotations

import argparse
import dataclasses

from rich.console import Console
from rich.table import Table

from dynaclimb.environment.courses import course
from dynaclimb.params import preset
from dynaclimb.simulation import reference
from dynaclimb.simulation.compiled import scene


def _params(kind: str, tier: str, seed: int, mu: float, rtol: float = 1e-10, atol: float = 1e-12):
    p = dataclasses.replace(preset("paper-sim"), environment=course(kind, tier, seed))
    if mu > 0:
        p = dataclasses.replace(p, contact=dataclasses.replace(p.contact, mu=mu))
    return dataclasses.replace(p, tolerances=dataclasses.replace(p.tolerances, rtol=rtol, atol=atol))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kind", default="pegs")
    ap.add_argument("--tier", default="hard")
    ap.add_argument("--seed", type=int, default=3404)
    ap.add_argument("--mu", type=float, default=0.3, help="friction coefficient (0: the preset's)")
    ap.add_argument("--leaps", type=int, default=40)
    ap.add_argument("--every", type=int, default=4, help="print every this many events")
    a = ap.parse_args()
    p = _params(a.kind, a.tier, a.seed, a.mu)
    fine = _params(a.kind, a.tier, a.seed, a.mu, rtol=1e-12, atol=1e-14)
    c = scene.simulate(p, leaps=a.leaps, record=False)
    r = reference.simulate(p, leaps=a.leaps, record=False)
    f = scene.simulate(fine, leaps=a.leaps, record=False)
    kinds = [e.kind for e in c.events]
    same = kinds == [e.kind for e in r.events] and kinds == [e.kind for e in f.events]
    table = Table(title=f"{a.kind}-{a.tier}-{a.seed}, {a.leaps} leaps: event times parting (s)")
    for col in ("event", "kind", "engines", "tolerances"):
        table.add_column(col, justify="right")
    n = min(len(c.events), len(r.events), len(f.events))
    for i in range(0, n, a.every):
        table.add_row(str(i + 1), c.events[i].kind, f"{abs(c.events[i].t - r.events[i].t):.1e}",
                      f"{abs(c.events[i].t - f.events[i].t):.1e}")
    console = Console()
    console.print(table)
    console.print(f"events: {len(c.events)} compiled, {len(r.events)} reference, {len(f.events)} at "
                  f"rtol 1e-12; the same kinds throughout: {same}; status {c.status.value}, "
                  f"{r.status.value}, {f.status.value}")


if __name__ == "__main__":
    main()
