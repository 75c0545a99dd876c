"""Growable row buffers for the compiled engine: dense samples and the event log.

A buffer is a 2-D float64 array with a row count kept beside it; a push that finds it
full returns a copy twice the size (numba cannot resize in place), so callers always
rebind ``buf, n = push_...(buf, n, ...)``.

Sample row (``SAMPLE_COLS`` = 24): t, q (x, y, theta, phi), q_dot (4), mode code,
wall forces (Fx, Fy) of the four corners (8), tau, kinetic, potential, motor_work,
friction_work (the segment's; the engine adds the run's), impact_loss.  Mode code -1 is
flight, 2 corner + wall a sticking stance on that corner, 8 + 2 (4 c1 + c2) + wall the
two-point contact of corners c1 and c2 on one wall, 40 + 4 corner + 2 wall + (0 up, 1 down)
a sliding stance (:func:`dynaclimb.simulation.compiled.api.mode_label`).

Event row (``EVENT_COLS`` = 26): t, kind (0 impact, 1 touchdown, 2 liftoff, 3 slip, 4 stick), corner, wall,
q_before (4), qd_before (4), q_after (4), qd_after (4), impulse (Fx, Fy) (N s),
motor_impulse (N m s), energy_loss (J), mode_after code, and the run's count of
large-mu (Painleve) resolutions so far.
"""

from __future__ import annotations

import numpy as np

from dynaclimb.simulation.compiled.jit import kernel

__all__ = ["SAMPLE_COLS", "EVENT_COLS", "grow", "push_sample", "push_event"]

SAMPLE_COLS = 24
EVENT_COLS = 26


@kernel
def grow(buf, n):
    """buf, or a copy with twice the rows when its n rows are all used."""
    if n < buf.shape[0]:
        return buf
    new = np.empty((max(16, 2 * buf.shape[0]), buf.shape[1]))
    new[:n] = buf[:n]
    return new


@kernel
def push_sample(SM, n, t, x, y, th, phi, xd, yd, thd, phid, mode, forces, tau, T, V, wm, loss):
    """Append one dense sample; returns (buffer, new count)."""
    SM = grow(SM, n)
    row = SM[n]
    row[0] = t
    row[1], row[2], row[3], row[4] = x, y, th, phi
    row[5], row[6], row[7], row[8] = xd, yd, thd, phid
    row[9] = mode
    for i in range(8):
        row[10 + i] = forces[i]
    row[18] = tau
    row[19] = T
    row[20] = V
    row[21] = wm
    row[22] = 0.0
    row[23] = loss
    return SM, n + 1


@kernel
def push_event(EV, n, t, kind, corner, wall, qb, qdb, qa, qda, ix, iy, motor_impulse, loss, mode_after,
               painleve):
    """Append one event; returns (buffer, new count)."""
    EV = grow(EV, n)
    row = EV[n]
    row[0] = t
    row[1] = kind
    row[2] = corner
    row[3] = wall
    for i in range(4):
        row[4 + i] = qb[i]
        row[8 + i] = qdb[i]
        row[12 + i] = qa[i]
        row[16 + i] = qda[i]
    row[20] = ix
    row[21] = iy
    row[22] = motor_impulse
    row[23] = loss
    row[24] = mode_after
    row[25] = painleve
    return EV, n + 1
