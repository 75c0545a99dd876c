"""The flight and contact phases of a run between two impacts, and the wall forces in each.

A phase is the interval between consecutive events (impact, lift-off; stick/slip changes
do not end one).  Contact phases carry the friction demand of the wall force on the main
corner (:class:`ContactForces`) and, where phi = 0 falls inside them, the split of the
wall's normal force at that instant (:class:`PhiZeroSplit`).  Headless and never simulates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dynaclimb.model import kinematics as model
from dynaclimb.trajectory import Trajectory

__all__ = ["ContactForces", "PhiZeroSplit", "Phase", "phase_list", "main_corner_forces",
           "unlogged_transitions", "com_height"]

NAN = math.nan


@dataclass(frozen=True)
class ContactForces:
    """Friction demand over one contact phase, from the wall force on the main corner.

    ``Fn_peak``: the largest normal force (N); ``ratio_at_peak``: abs(F_t)/F_n there;
    ``Ft_end``, ``Fn_end``: the tangential and normal force at the phase's end (N);
    ``ay_end``: the CoM's vertical acceleration there, sum F_y / m - g (m/s^2); ``weight``:
    m g (N); ``ratio_median``: the median abs(F_t)/F_n; ``above1_last``, ``above2_last``:
    how long before the end the ratio stays above 1 and 2 (s); ``frac_above1``: the share
    of samples above 1; ``duration_contact``: the phase's length (s).
    """

    Fn_peak: float
    ratio_at_peak: float
    Ft_end: float
    Fn_end: float
    ay_end: float
    weight: float
    ratio_median: float
    above1_last: float
    above2_last: float
    frac_above1: float
    duration_contact: float


@dataclass(frozen=True)
class PhiZeroSplit:
    """The wall's normal force at the instant phi = 0 of a stance, term by term (N).

    F_n = n . m a_CoM exactly (gravity is vertical), and m a_CoM is the sum of m a_H (the
    hinge, ``Fn_hinge``), the body's own term (``Fn_body``) and the bob's tangential
    m_p l_p psi_ddot (cos psi, -sin psi) (``Fn_bob_tangential``) and centripetal
    -m_p l_p psi_dot^2 (sin psi, cos psi) (``Fn_bob_centripetal``); ``Fn_sum`` is their sum
    from a spline of the samples, ``Fn_recorded`` the simulator's normal force.
    ``t_rel``: the instant after the stance's start (s); ``theta``, ``psi`` (rad),
    ``psi_dot`` (rad/s) there.
    """

    t_rel: float
    theta: float
    psi: float
    psi_dot: float
    Fn_hinge: float
    Fn_body: float
    Fn_bob_tangential: float
    Fn_bob_centripetal: float
    Fn_sum: float
    Fn_recorded: float


@dataclass(frozen=True)
class Phase:
    """One flight or contact phase between two events.

    ``kind``: "flight" or "contact"; ``label``: the mode labels seen; ``t0``, ``t1``,
    ``duration`` (s); the events that start and end it (``start_kind``, ``end_kind``,
    ``start_corner``, ``end_corner`` as corner@wall, ``wall``); theta at its ends
    (``theta0``, ``theta1``, rad, not mirror-normalised) and its change ``dtheta`` (rad);
    ``peak_theta_dot``: the largest abs(theta_dot) (rad/s); ``rise``: the CoM's height
    change (m); ``slip``: a slip mode appears.  Contact phases also carry ``forces`` and
    ``phi0`` (None where there are too few samples, or no phi = 0 inside).
    """

    kind: str
    label: str
    t0: float
    t1: float
    duration: float
    start_kind: str
    end_kind: str
    start_corner: str
    end_corner: str
    wall: str
    theta0: float
    theta1: float
    dtheta: float
    peak_theta_dot: float
    rise: float
    slip: bool
    forces: ContactForces | None = None
    phi0: PhiZeroSplit | None = None


def com_height(q, robot) -> float:
    """The CoM height of configuration ``q`` (m)."""
    return float(model.com(np.asarray(q, float), robot)[1])


def main_corner_forces(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per sample: normal |F_x| and tangential F_y of the corner carrying most normal force (N)."""
    Fn_all = np.abs(F[:, :, 0])
    k = np.argmax(Fn_all, axis=1)
    rows = np.arange(len(F))
    return Fn_all[rows, k], F[rows, k, 1]


def phase_list(tr: Trajectory, t_a: float, t_b: float) -> list[Phase]:
    """Flight and contact phases between the events at t_a and t_b (one each)."""
    robot = tr.params.robot
    evs = [e for e in tr.events if t_a - 1e-12 <= e.t <= t_b + 1e-12 and e.kind != "end"]
    # stick/slip changes do not end a phase
    evs = [e for e in evs if e.kind not in ("stick", "slip")]
    phases = []
    for start, end in zip(evs[:-1], evs[1:]):
        if end.t - start.t <= 0.0:
            continue
        airborne = start.mode_after == "flight"
        inside = (tr.t > start.t) & (tr.t < end.t)
        thd = np.concatenate([[start.qd_after[2], end.qd_before[2]], tr.qd[inside, 2]])
        labels = sorted({tr.modes[m] for m in tr.mode[inside]}) if inside.any() else [start.mode_after]
        phases.append(Phase(
            kind="flight" if airborne else "contact",
            label=", ".join(labels),
            t0=start.t, t1=end.t, duration=end.t - start.t,
            start_kind=start.kind, end_kind=end.kind,
            start_corner=f"{start.corner}@{start.wall}", end_corner=f"{end.corner}@{end.wall}",
            wall=start.wall,
            theta0=start.q_after[2], theta1=end.q_before[2],
            dtheta=end.q_before[2] - start.q_after[2],
            peak_theta_dot=float(np.max(np.abs(thd))),
            rise=com_height(end.q_before, robot) - com_height(start.q_after, robot),
            slip=any("slip" in lab for lab in labels),
            forces=None if airborne else _contact_forces(tr, start, end),
            phi0=None if airborne else _phi_zero_split(tr, start, end),
        ))
    return phases


def _contact_forces(tr: Trajectory, start, end) -> ContactForces | None:
    """Friction demand over one contact phase (wall force on the main corner)."""
    m = tr.params.robot.m_total
    g = tr.params.gravity.g_eff
    sel = (tr.t >= start.t) & (tr.t <= end.t) & np.array(
        [tr.modes[k] != "flight" for k in tr.mode])
    if sel.sum() < 3:
        return None
    t = tr.t[sel]
    Fn, Ft = main_corner_forces(tr.forces[sel])
    peak = float(Fn.max())
    ratio = np.where(Fn > 1e-9 * max(peak, 1e-12), np.abs(Ft) / np.maximum(Fn, 1e-300), np.inf)
    i_peak = int(np.argmax(Fn))

    def last_time_above(limit):
        """Time before the phase's end from which |F_t|/F_n stays above ``limit``."""
        above = ratio > limit
        if not above[-1]:
            return 0.0
        j = len(above) - 1
        while j > 0 and above[j - 1]:
            j -= 1
        return float(end.t - t[j])

    Fy_end = float(tr.forces[sel][-1, :, 1].sum())
    finite = np.isfinite(ratio)
    return ContactForces(
        Fn_peak=peak, ratio_at_peak=float(ratio[i_peak]),
        Ft_end=float(Ft[-1]), Fn_end=float(Fn[-1]),
        ay_end=Fy_end / m - g, weight=m * g,
        ratio_median=float(np.median(ratio[finite])) if finite.any() else NAN,
        above1_last=last_time_above(1.0), above2_last=last_time_above(2.0),
        frac_above1=float(np.mean(ratio > 1.0)), duration_contact=end.t - start.t,
    )


def _phi_zero_split(tr: Trajectory, start, end) -> PhiZeroSplit | None:
    """The normal force split at the instant phi = 0, if it falls inside this stance."""
    from scipy.interpolate import CubicSpline

    p = tr.params
    r = p.robot
    w, phase = p.drive.omega, p.drive.phase
    k0 = math.ceil((w * start.t + phase) / math.pi)
    tz = (k0 * math.pi - phase) / w
    if not (start.t < tz < end.t):
        return None
    sel = (tr.t > start.t) & (tr.t < end.t)
    t, idx = np.unique(tr.t[sel], return_index=True)
    if len(t) < 6:
        return None
    q = tr.q[sel][idx]
    qd = tr.qd[sel][idx]
    F = tr.forces[sel][idx]
    spl_qd = CubicSpline(t, qd[:, :3])
    th = float(CubicSpline(t, q[:, 2])(tz))
    thd = float(spl_qd(tz)[2])
    acc = spl_qd(tz, 1)  # x_ddot, y_ddot, theta_ddot
    phi, phid, phidd = p.drive.phi(tz)
    psi, psid, psidd = th + phi, thd + phid, acc[2] + phidd
    sgn = model.wall_sign(model.WALLS.index(start.wall))  # wall normal (into the channel) = (sgn, 0)
    hinge = r.m_total * acc[0]
    c = r.body_com
    body = r.m_body * c * (acc[2] * math.cos(th) - thd ** 2 * math.sin(th))
    bob_t = r.m_p * r.l_p * psidd * math.cos(psi)
    bob_c = -r.m_p * r.l_p * psid ** 2 * math.sin(psi)
    Fx = CubicSpline(t, F[:, :, 0].sum(axis=1))(tz)
    return PhiZeroSplit(t_rel=tz - start.t, theta=th, psi=psi, psi_dot=psid,
                        Fn_hinge=sgn * hinge, Fn_body=sgn * body, Fn_bob_tangential=sgn * bob_t,
                        Fn_bob_centripetal=sgn * bob_c,
                        Fn_sum=sgn * (hinge + body + bob_t + bob_c), Fn_recorded=float(sgn * Fx))


def unlogged_transitions(tr: Trajectory) -> int:
    """Contact-state changes in the samples (e.g. stick -> slip+) with no event at that time."""
    times = np.array(sorted(e.t for e in tr.events))
    n = 0
    for i in range(1, len(tr.t)):
        a, b = tr.modes[tr.mode[i - 1]], tr.modes[tr.mode[i]]
        if a != b and a != "flight" and b != "flight":
            if not len(times) or np.min(np.abs(times - tr.t[i])) > 1e-12:
                n += 1
    return n
