"""The contact events of an orbit, leap by leap."""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.analysis import limitcycle as lc
from dynaclimb.model import kinematics as model
from dynaclimb.simulation import check_engine, simulate
from dynaclimb.params import ClimberParams

# -- the gait on an orbit ---------------------------------------------------------------

def orbit_events(params: ClimberParams, z: np.ndarray, corner: int, leaps: int, *,
                 engine: str = "auto") -> list[list[str]]:
    """The contact events of ``leaps`` leaps from section point ``z`` (on the right
    wall), one list per leap, each read as a leap from the right wall to the left one
    (a leap from the left wall is mirrored): e.g. ``["liftoff bottom-right@right",
    "impact top-right@right", "liftoff top-right@right", "impact bottom-left@left"]``.

    A leap ends, as in :func:`dynaclimb.analysis.limitcycle.return_map`, at the first event on
    the other wall after which a corner sticks (:func:`dynaclimb.analysis.section.is_landing`).
    An impact after which the corner does not stay on the wall is written ``impact*`` (a
    bounce: with e = 0 the wall would have to pull).
    ``engine`` ("auto", "compiled" or "reference") runs the simulation
    (:func:`dynaclimb.simulation.simulate`).
    """
    check_engine(engine)
    p = lc.section_start(params, z, corner)
    t_end = p.start.t0 + (leaps + 2) * 2 * math.pi / params.drive.omega
    traj = simulate(p, leaps=leaps + 1, t_end=t_end, record=False, engine=engine)
    out: list[list[str]] = [[]]
    wall_from = "right"
    for e in traj.events:
        if e.kind not in ("impact", "touchdown", "liftoff", "stick", "slip") or e.corner is None:
            continue
        c, wall = model.CORNERS.index(e.corner), e.wall
        if wall_from == "left":  # mirror: read the leap as one from the right wall
            c, wall = c ^ 1, ("right" if e.wall == "left" else "left")
        kind = e.kind
        if kind in ("impact", "touchdown") and e.mode_after == "flight":
            kind += "*"
        out[-1].append(f"{kind} {model.CORNERS[c]}@{wall}")
        if e.wall != wall_from and lc.is_landing(e, p):
            wall_from = e.wall
            if len(out) >= leaps:
                break
            out.append([])
    return out
