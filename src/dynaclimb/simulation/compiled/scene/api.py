"""Python entry point of the scene engine: :func:`simulate` -> Trajectory (the reference's layout)."""

from __future__ import annotations

import numpy as np

from dynaclimb.simulation.compiled.scene.loop import Unsupported, run
from dynaclimb.trajectory import Trajectory

__all__ = ["simulate", "Unsupported"]


def simulate(params, *, leaps=40, t_end=None, record=True, drive=None) -> Trajectory:
    """One run of the compiled scene engine: the samples, events, modes and stats of
    :func:`dynaclimb.simulation.reference.simulate`, ``stats["engine"] == "compiled"``
    (``drive``: a drive segment in place of ``params.drive``, as there).
    Raises :class:`Unsupported` (one-line reason) where a decision is too close to call."""
    r = run(params, leaps, t_end, bool(record), drive)
    stats = {"nfev": int(r.nfev), "leaps": r.n_leaps, "events": len(r.events),
             "painleve_fallbacks": r.sim.painleve, "painleve_after_event": r.painleve_marks,
             "wall_time": r.wall_time, "engine": "compiled"}
    if r.rows:
        S = np.concatenate(r.rows)
        mode = np.concatenate([np.full(len(rows), mi, dtype=int) for rows, mi in zip(r.rows, r.row_modes)])
        arrays = dict(t=S[:, 0].copy(), q=S[:, 1:5].copy(), qd=S[:, 5:9].copy(), mode=mode,
                      forces=S[:, 10:18].reshape(-1, 4, 2).copy(), tau=S[:, 18].copy(),
                      kinetic=S[:, 19].copy(), potential=S[:, 20].copy(), motor_work=S[:, 21].copy(),
                      friction_work=S[:, 22].copy(), impact_loss=S[:, 23].copy())
    else:
        arrays = dict(t=np.zeros(0), q=np.zeros((0, 4)), qd=np.zeros((0, 4)), mode=np.zeros(0, dtype=int),
                      forces=np.zeros((0, 4, 2)), tau=np.zeros(0), kinetic=np.zeros(0), potential=np.zeros(0),
                      motor_work=np.zeros(0), friction_work=np.zeros(0), impact_loss=np.zeros(0))
    return Trajectory(params=params, modes=r.modes, events=r.events, status=r.status, message=r.message,
                      stats=stats, **arrays)
