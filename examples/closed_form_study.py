"""The paper's closed-form leap (eqs. 4, 8, 9, 10) against the full hybrid model.

For the two presets ("paper-sim", "paper-experiment") this study

1. measures, in steady state, how far the closed form's three assumptions hold
   (body still in stance, lift-off at phi = 0, velocities vanishing at impact) and
   compares eqs. (4), (8), (9), (10) with the simulated lift-off velocity, flight
   time, leap and transition angle;
2. splits each steady leap's height gain into flight (lift-off to impact) and
   contact (impact to lift-off);
3. moves each generalisation of DESIGN.md away from the paper's idealisation, one
   at a time (hinge_height, I_p, m_body, mu, e), and reports dy_leap, gait,
   theta_trans and the run status -- failed runs are rows, never crashes;
4. backs the physical explanations in the report with measured numbers.

It prints every table and regenerates ``docs/closed-form-vs-full-model.md`` and the
figures in ``docs/img/``::

    .venv/bin/python examples/closed_form_study.py             # about 2 minutes on 2 cores
    .venv/bin/python examples/closed_form_study.py --no-doc    # print only
    .venv/bin/python examples/closed_form_study.py --jobs 1    # one process

Nothing here tunes the model toward a published number: every run uses a preset
with one documented change, and the paper's figures appear only as references.
"""

from __future__ import annotations

import argparse
import math
import multiprocessing as mp
import sys
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dynaclimb.model import analytic
from dynaclimb.model import contact
from dynaclimb import simulation
from dynaclimb.analysis import metrics
from dynaclimb.model import kinematics as model
from dynaclimb.params import ClimberParams, preset

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "closed-form-vs-full-model.md"
IMG = ROOT / "docs" / "img"
PRESETS = ("paper-sim", "paper-experiment")
LEAPS = 60
RUN_TIMEOUT = 150.0  # s of wall time per run before it is stopped and reported
NAN = math.nan
COMMAND = ".venv/bin/python examples/closed_form_study.py"


# ----------------------------------------------------------------------------------------
# The runs: each preset, and each generalisation moved away from the idealisation
# ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Task:
    """One simulation: a preset with one group of overrides."""

    preset: str
    group: str  # "baseline", "hinge_height", "I_p", "m_body", "mu", "e"
    value: float
    overrides: dict = field(default_factory=dict)
    detailed: bool = False  # keep the full phase analysis and plot arrays

    @property
    def key(self) -> tuple:
        return (self.preset, self.group, self.value)


GROUP_UNITS = {"hinge_height": "m", "I_p": "kg m^2", "m_body": "kg", "mu": "", "e": ""}
GROUP_VALUES = {
    "hinge_height": (0.0, 0.005, 0.01, 0.015, 0.02),
    "I_p": (0.0, 1e-5, 5e-5, 1e-4, 2e-4),
    "m_body": (0.0, 0.01, 0.03, 0.05),
    "mu": (math.inf, 200.0, 20.0, 10.0, 5.0, 2.0, 1.0, 0.5, 0.3),
    "e": (0.0, 0.05, 0.1, 0.3),
}
BASE_VALUE = {"hinge_height": 0.0, "I_p": 0.0, "m_body": 0.0, "mu": math.inf, "e": 0.0}


def overrides_for(name: str, group: str, value: float) -> dict:
    """The parameter change of one sweep point (DESIGN.md's names)."""
    p = preset(name)
    if group == "hinge_height":
        return {"robot": {"hinge_height": value}}
    if group == "I_p":
        return {"robot": {"I_p": value}}
    if group == "m_body":
        L, W = p.robot.L, p.robot.W
        # a uniform rectangle: CoM at mid-length (hinge at the bottom edge), I = m (L^2 + W^2) / 12
        return {"robot": {"m_body": value, "body_com": 0.5 * L,
                          "I_body": value * (L * L + W * W) / 12.0}}
    if group == "mu":
        return {"contact": {"mu": value}}
    if group == "e":
        return {"contact": {"e": value}}
    raise ValueError(group)


def all_tasks() -> list[Task]:
    tasks = []
    for name in PRESETS:
        tasks.append(Task(name, "baseline", NAN, {}, detailed=True))
        for group, values in GROUP_VALUES.items():
            for v in values:
                if group in BASE_VALUE and v == BASE_VALUE[group]:
                    continue  # the baseline run stands for the idealised value
                tasks.append(Task(name, group, v, overrides_for(name, group, v)))
    # longest first, so the two workers finish together
    return sorted(tasks, key=lambda t: (t.preset != "paper-experiment", not t.detailed))


# ----------------------------------------------------------------------------------------
# Analysis of one trajectory
# ----------------------------------------------------------------------------------------

def _side(wall: str | None) -> float:
    """+1 at the right wall, -1 at the left: mirror-normalises x, theta, phi."""
    return 1.0 if wall == "right" else -1.0


def _corner_wall(corner: str, wall: str) -> tuple[int, int]:
    return model.CORNERS.index(corner), model.WALLS.index(wall)


def _com_y(q, robot) -> float:
    return float(model.com(np.asarray(q, float), robot)[1])


def _com_x(q, robot) -> float:
    return float(model.com(np.asarray(q, float), robot)[0])


def _vcom(q, qd, robot) -> np.ndarray:
    return model.com_velocity(np.asarray(q, float), np.asarray(qd, float), robot)


def _phi_zero_offset(t: float, params: ClimberParams) -> float:
    """t minus the nearest time at which phi(t) = A sin(omega t + phase) is zero (s)."""
    w, ph = params.drive.omega, params.drive.phase
    k = round((w * t + ph) / math.pi)
    return t - (k * math.pi - ph) / w


def body_still_liftoff(params: ClimberParams, theta: float) -> dict:
    """Lift-off phase if the body stood still at angle ``theta`` (right wall, theta > 0).

    The paper's own "body still" premise makes the wall's normal force proportional to the
    bob's horizontal acceleration, l_p (phi_ddot cos psi - phi_dot^2 sin psi), psi = theta + phi.
    Its tangential part vanishes at phi = 0, but the centripetal part does not: the normal
    force reaches zero only when phi_ddot cos psi = phi_dot^2 sin psi.  Returns phi and the
    time after phi = 0 at which that happens (drive phase s in (pi, 3 pi / 2)).
    """
    A, w = params.drive.A, params.drive.omega

    def f(s):
        phi = A * math.sin(s)
        psi = theta + phi
        return (-A * math.sin(s)) * math.cos(psi) - (A * math.cos(s)) ** 2 * math.sin(psi)

    lo, hi = math.pi, 1.5 * math.pi
    if not (f(lo) < 0 < f(hi)):
        return {"phi": NAN, "dt": NAN, "ds": NAN}
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(mid) < 0:
            lo = mid
        else:
            hi = mid
    s = 0.5 * (lo + hi)
    return {"phi": A * math.sin(s), "dt": (s - math.pi) / w, "ds": s - math.pi}


def _main_corner_forces(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per sample: normal |F_x| and tangential F_y of the corner carrying most normal force."""
    Fn_all = np.abs(F[:, :, 0])
    k = np.argmax(Fn_all, axis=1)
    rows = np.arange(len(F))
    return Fn_all[rows, k], F[rows, k, 1]


def phase_list(tr, t_a: float, t_b: float) -> list[dict]:
    """Flight and contact phases between the impacts at t_a and t_b (one row each)."""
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
        ph = dict(
            kind="flight" if airborne else "contact",
            label=", ".join(labels),
            t0=start.t, t1=end.t, duration=end.t - start.t,
            start_kind=start.kind, end_kind=end.kind,
            start_corner=f"{start.corner}@{start.wall}", end_corner=f"{end.corner}@{end.wall}",
            wall=start.wall,
            theta0=start.q_after[2], theta1=end.q_before[2],
            dtheta=end.q_before[2] - start.q_after[2],
            peak_theta_dot=float(np.max(np.abs(thd))),
            rise=_com_y(end.q_before, robot) - _com_y(start.q_after, robot),
            slip=any("slip" in lab for lab in labels),
        )
        if not airborne:
            ph.update(_contact_forces(tr, start, end))
            ph.update(_phi_zero_decomposition(tr, start, end))
        phases.append(ph)
    return phases


def _contact_forces(tr, start, end) -> dict:
    """Friction demand over one contact phase (wall force on the main corner)."""
    m = tr.params.robot.m_total
    g = tr.params.gravity.g_eff
    sel = (tr.t >= start.t) & (tr.t <= end.t) & np.array(
        [tr.modes[k] != "flight" for k in tr.mode])
    if sel.sum() < 3:
        return {}
    t = tr.t[sel]
    Fn, Ft = _main_corner_forces(tr.forces[sel])
    peak = float(Fn.max())
    ratio = np.where(Fn > 1e-9 * max(peak, 1e-12), np.abs(Ft) / np.maximum(Fn, 1e-300), np.inf)
    i_peak = int(np.argmax(Fn))
    dur = end.t - start.t

    def last_time_below(limit):
        """Time before the phase's end from which |F_t|/F_n stays above ``limit``."""
        above = ratio > limit
        if not above[-1]:
            return 0.0
        j = len(above) - 1
        while j > 0 and above[j - 1]:
            j -= 1
        return float(end.t - t[j])

    Fy_end = float(tr.forces[sel][-1, :, 1].sum())
    return dict(
        Fn_peak=peak, ratio_at_peak=float(ratio[i_peak]),
        Ft_end=float(Ft[-1]), Fn_end=float(Fn[-1]),
        ay_end=Fy_end / m - g, weight=m * g,
        ratio_median=float(np.median(ratio[np.isfinite(ratio)])) if np.isfinite(ratio).any() else NAN,
        above1_last=last_time_below(1.0), above2_last=last_time_below(2.0),
        frac_above1=float(np.mean(ratio > 1.0)), duration_contact=dur,
    )


def _phi_zero_decomposition(tr, start, end) -> dict:
    """Split the wall's normal force at the instant phi = 0 (if it falls in this stance).

    F_n = n . m a_CoM exactly (gravity is vertical), and m a_CoM is the sum of
    m a_H (the hinge), the body's own term, and the bob's tangential
    m_p l_p psi_ddot (cos psi, -sin psi) and centripetal -m_p l_p psi_dot^2 (sin psi, cos psi).
    """
    from scipy.interpolate import CubicSpline

    p = tr.params
    r = p.robot
    w, phase = p.drive.omega, p.drive.phase
    k0 = math.ceil((w * start.t + phase) / math.pi)
    tz = (k0 * math.pi - phase) / w
    if not (start.t < tz < end.t):
        return {"phi0": None}
    sel = (tr.t > start.t) & (tr.t < end.t)
    t, idx = np.unique(tr.t[sel], return_index=True)
    if len(t) < 6:
        return {"phi0": None}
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
    return {"phi0": dict(t_rel=tz - start.t, theta=th, psi=psi, psi_dot=psid,
                         Fn_hinge=sgn * hinge, Fn_body=sgn * body, Fn_bob_tangential=sgn * bob_t,
                         Fn_bob_centripetal=sgn * bob_c,
                         Fn_sum=sgn * (hinge + body + bob_t + bob_c), Fn_recorded=float(sgn * Fx))}


def impact_rows(tr, t_a: float, t_b: float) -> list[dict]:
    """Velocities just before and after each impact in [t_a, t_b)."""
    r = tr.params.robot
    rows = []
    for e in tr.events:
        if e.kind != "impact" or not (t_a - 1e-12 <= e.t < t_b - 1e-12):
            continue
        c, w = _corner_wall(e.corner, e.wall)
        qb, qdb, qda = np.array(e.q_before), np.array(e.qd_before), np.array(e.qd_after)
        vb, va = _vcom(qb, qdb, r), _vcom(qb, qda, r)
        vc = contact.contact_kinematics(qb, qdb, r, c, w)[1]  # (normal into channel, tangential +y)
        Jn, Jt = abs(e.impulse[0]), e.impulse[1]
        rows.append(dict(
            t=e.t, corner=f"{e.corner}@{e.wall}", mode_after=e.mode_after,
            theta=_side(e.wall) * qb[2],
            thd_before=abs(qdb[2]), thd_after=abs(qda[2]),
            vcom_before=float(np.hypot(*vb)), vcom_after=float(np.hypot(*va)),
            vcom_b=(-_side(e.wall) * vb[0], vb[1]), vcom_a=(-_side(e.wall) * va[0], va[1]),
            vh_before=float(np.hypot(qdb[0], qdb[1])), vh_after=float(np.hypot(qda[0], qda[1])),
            corner_vn=float(vc[0]), corner_vt=float(vc[1]),
            Jn=Jn, Jt=Jt, impulse_ratio=abs(Jt) / Jn if Jn > 0 else NAN,
            dvy=float(va[1] - vb[1]), energy_loss=e.energy_loss))
    return rows


def departure_rows(tr, t_a: float, t_b: float) -> list[dict]:
    """Every event in [t_a, t_b) after which the robot flies (lift-off, or an impact that rebounds)."""
    p = tr.params
    r = p.robot
    rows = []
    for e in tr.events:
        if e.mode_after != "flight" or e.kind not in ("liftoff", "impact"):
            continue
        if not (t_a - 1e-12 <= e.t < t_b - 1e-12):
            continue
        s = _side(e.wall)
        q, qd = np.array(e.q_after), np.array(e.qd_after)
        v = _vcom(q, qd, r)
        th, ph = q[2], q[3]
        psi, psid = th + ph, qd[2] + qd[3]
        m = r.m_total
        bob = (r.m_p / m) * r.l_p * psid * np.array([math.cos(psi), -math.sin(psi)])
        body = (r.m_body / m) * r.body_com * qd[2] * np.array([math.cos(th), -math.sin(th)])
        eq4_here = r.m_p / (r.m_b + r.m_p) * r.l_p * abs(qd[3])
        dt0 = _phi_zero_offset(e.t, p)
        rows.append(dict(
            t=e.t, kind=e.kind, corner=f"{e.corner}@{e.wall}", wall=e.wall,
            theta=s * th, phi=s * ph, psi=s * psi, phi_dot=s * qd[3], theta_dot=s * qd[2],
            dt_phi0=dt0, ds_phi0=dt0 * p.drive.omega,
            hinge_offset=s * q[0],  # hinge x measured from the channel centre toward the wall left
            com_dist_wall=0.5 * p.channel.d - s * _com_x(q, r),
            v_away=-s * v[0], v_up=v[1],
            vh_away=-s * qd[0], vh_up=qd[1],
            bob_away=-s * bob[0], bob_up=bob[1], body_away=-s * body[0], body_up=body[1],
            eq4_here_away=eq4_here * math.cos(th), eq4_here_up=eq4_here * abs(math.sin(th)),
        ))
    return rows


def leap_rows(tr, rows: list[dict], phases: list[dict], deps: list[dict]) -> list[dict]:
    """Per steady leap: the final flight, the height split and the state at departure."""
    p = tr.params
    r = p.robot
    out = []
    for lr in rows:
        t0, t1 = lr["t_start"], lr["t_end"]
        ph = [x for x in phases if t0 - 1e-12 <= x["t0"] < t1 - 1e-12]
        dep = [d for d in deps if t0 - 1e-12 <= d["t"] < t1 - 1e-12]
        dep = dep[-1] if dep else None
        imp = next(e for e in tr.events if e.kind == "impact" and abs(e.t - t1) < 1e-12)
        x_dep = NAN
        if dep is not None:
            ev = next(e for e in tr.events if abs(e.t - dep["t"]) < 1e-12 and e.mode_after == "flight")
            x_dep = _com_x(ev.q_after, r)
        x_imp = _com_x(imp.q_before, r)
        out.append(dict(
            t0=t0, t1=t1, wall=lr["wall"], corner=lr["corner"], dy=lr["dy"],
            rise_flight=sum(x["rise"] for x in ph if x["kind"] == "flight"),
            rise_contact=sum(x["rise"] for x in ph if x["kind"] == "contact"),
            n_flights=sum(x["kind"] == "flight" for x in ph),
            time_flight=sum(x["duration"] for x in ph if x["kind"] == "flight"),
            time_contact=sum(x["duration"] for x in ph if x["kind"] == "contact"),
            dep=dep, airborne=(t1 - dep["t"]) if dep else NAN,
            final_rise=(_com_y(imp.q_before, r) - _com_y(
                next(e for e in tr.events if abs(e.t - dep["t"]) < 1e-12
                     and e.mode_after == "flight").q_after, r)) if dep else NAN,
            com_travel=abs(x_imp - x_dep),
            com_dist_arrival=0.5 * p.channel.d - _side(lr["wall"]) * x_imp,
            impact_theta=lr["impact_theta"],
        ))
    return out


def analyse(tr, s) -> dict:
    """Detailed steady-state analysis of one trajectory (one whole steady period)."""
    rows = metrics.leap_table(tr)
    n = s.period
    if n == 0 or s.steady_leaps == 0:
        return {"ok": False, "why": f"no steady state ({s.gait})"}
    steady = rows[len(rows) - s.steady_leaps:]
    period = steady[-n:]  # the last whole steady period
    t_a, t_b = period[0]["t_start"], period[-1]["t_end"]
    phases = phase_list(tr, t_a, t_b)
    deps = departure_rows(tr, t_a, t_b)
    out = dict(ok=True, period=n, t_a=t_a, t_b=t_b, phases=phases,
               impacts=impact_rows(tr, t_a, t_b), departures=deps,
               leaps=leap_rows(tr, period, phases, deps))
    try:
        out["closed_form"] = analytic.closed_form(tr.params).to_dict()
        out["body_still"] = body_still_liftoff(tr.params, out["closed_form"]["theta_trans"])
    except Exception as exc:  # eq. (10) has no root for this geometry
        out["closed_form"] = None
        out["body_still"] = {"phi": NAN, "dt": NAN, "ds": NAN, "why": str(exc)}
    return out


def height_split(tr, s) -> dict:
    """Mean CoM rise per steady leap in flight and in contact, over all steady leaps."""
    rows = metrics.leap_table(tr)
    if s.period == 0 or s.steady_leaps == 0:
        return {"flight": NAN, "contact": NAN}
    steady = rows[len(rows) - s.steady_leaps:]
    phases = phase_list(tr, steady[0]["t_start"], steady[-1]["t_end"])
    deps = departure_rows(tr, steady[0]["t_start"], steady[-1]["t_end"])
    v_up = []
    for lr in steady:
        mine = [d for d in deps if lr["t_start"] - 1e-12 <= d["t"] < lr["t_end"] - 1e-12]
        if mine:
            v_up.append(mine[-1]["v_up"])
    k = len(steady)
    return {"flight": sum(x["rise"] for x in phases if x["kind"] == "flight") / k,
            "contact": sum(x["rise"] for x in phases if x["kind"] == "contact") / k,
            "v_up": float(np.mean(v_up)) if v_up else NAN,
            "slip": any(x.get("slip") for x in phases),
            "corners": sorted({x["start_corner"] for x in phases if x["kind"] == "contact"}
                              | {f"{e.corner}@{e.wall}" for e in tr.events
                                 if e.kind == "impact" and steady[0]["t_start"] - 1e-12 <= e.t
                                 <= steady[-1]["t_end"]})}


def plot_arrays(tr, s) -> dict | None:
    """theta, phi, CoM height and the wall force over the last two steady leaps."""
    rows = metrics.leap_table(tr)
    if s.period == 0:
        return None
    k = max(2, s.period)
    t_a, t_b = rows[-k]["t_start"], rows[-1]["t_end"]
    sel = (tr.t >= t_a) & (tr.t <= t_b)
    r = tr.params.robot
    Fn, Ft = _main_corner_forces(tr.forces[sel])
    comy = np.array([_com_y(q, r) for q in tr.q[sel]])
    return dict(t=tr.t[sel] - t_a, theta=tr.q[sel, 2], phi=tr.q[sel, 3], comy=comy - comy[0],
                Fn=Fn, Ft=Ft, contact=np.array([tr.modes[m] != "flight" for m in tr.mode[sel]]))


def unlogged_transitions(tr) -> int:
    """Contact-state changes in the samples (e.g. stick -> slip+) with no event at that time."""
    times = np.array(sorted(e.t for e in tr.events))
    n = 0
    for i in range(1, len(tr.t)):
        a, b = tr.modes[tr.mode[i - 1]], tr.modes[tr.mode[i]]
        if a != b and a != "flight" and b != "flight":
            if not len(times) or np.min(np.abs(times - tr.t[i])) > 1e-12:
                n += 1
    return n


def run_task(task: Task) -> dict:
    """Simulate one task; every failure becomes a row (status 'exception')."""
    t0 = time.perf_counter()
    res: dict[str, Any] = dict(task=task, status="exception", message="", gait="", period=0,
                               dy_leap=NAN, theta_trans=NAN, flight_rise=NAN, liftoff_phi=NAN,
                               mu_required=NAN, mu_required_impact=NAN, steady_leaps=0,
                               split={"flight": NAN, "contact": NAN}, detail=None, plot=None,
                               analysis_error=None, n_impacts=0, modes=[])
    try:
        params = ClimberParams.from_dict(task.overrides, base=preset(task.preset))
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            tr = simulation.simulate(params, leaps=LEAPS)
        res["warnings"] = sorted({f"{Path(w.filename).name}:{w.lineno}: {w.message}" for w in caught})
        s = metrics.summarize(tr)
        res.update(status=s.status, message=s.message, gait=s.gait, period=s.period,
                   dy_leap=s.dy_leap, theta_trans=s.theta_trans, flight_rise=s.flight_rise,
                   liftoff_phi=s.liftoff_phi, mu_required=s.mu_required,
                   mu_required_impact=s.mu_required_impact, steady_leaps=s.steady_leaps,
                   mu_required_held=getattr(s, "mu_required_held", s.mu_required),
                   t_end=float(tr.t[-1]) if len(tr.t) else NAN, n_events=len(tr.events),
                   n_impacts=sum(e.kind == "impact" for e in tr.events), modes=list(tr.modes),
                   n_unlogged=unlogged_transitions(tr))
        try:
            res["split"] = height_split(tr, s)
            if task.detailed:
                res["detail"] = analyse(tr, s)
                res["plot"] = plot_arrays(tr, s)
        except Exception:
            res["analysis_error"] = traceback.format_exc(limit=3)
    except Exception as exc:
        res["message"] = f"{type(exc).__name__}: {exc}"
        res["traceback"] = traceback.format_exc(limit=4)
    res["wall_time"] = time.perf_counter() - t0
    return res


# ----------------------------------------------------------------------------------------
# Running: at most ``jobs`` worker processes, each run with a wall-time limit
# ----------------------------------------------------------------------------------------

def _worker(task: Task, conn) -> None:
    try:
        conn.send(run_task(task))
    finally:
        conn.close()


def run_all(tasks: list[Task], jobs: int) -> dict[tuple, dict]:
    results: dict[tuple, dict] = {}
    if jobs <= 1:
        for t in tasks:
            results[t.key] = run_task(t)
            _progress(results[t.key])
        return results
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
    pending = list(tasks)
    running: list[tuple[Task, Any, Any, float]] = []
    while pending or running:
        while pending and len(running) < jobs:
            t = pending.pop(0)
            parent, child = ctx.Pipe(duplex=False)
            proc = ctx.Process(target=_worker, args=(t, child), daemon=True)
            proc.start()
            child.close()
            running.append((t, proc, parent, time.perf_counter()))
        still = []
        for t, proc, conn, started in running:
            if conn.poll(0.02):
                try:
                    results[t.key] = conn.recv()
                except EOFError:
                    results[t.key] = _failed(t, f"worker died (exit code {proc.exitcode})", started)
                proc.join()
                _progress(results[t.key])
            elif not proc.is_alive():
                proc.join()
                results[t.key] = _failed(t, f"worker died (exit code {proc.exitcode})", started)
                _progress(results[t.key])
            elif time.perf_counter() - started > RUN_TIMEOUT:
                proc.terminate()  # our own worker, by its handle
                proc.join()
                results[t.key] = _failed(t, f"stopped after {RUN_TIMEOUT:g} s of wall time", started)
                results[t.key]["status"] = "timeout"
                _progress(results[t.key])
            else:
                still.append((t, proc, conn, started))
        running = still
    return results


def _failed(task: Task, why: str, started: float) -> dict:
    return dict(task=task, status="exception", message=why, gait="", period=0, dy_leap=NAN,
                theta_trans=NAN, flight_rise=NAN, liftoff_phi=NAN, mu_required=NAN,
                mu_required_impact=NAN, steady_leaps=0, split={"flight": NAN, "contact": NAN},
                detail=None, plot=None, analysis_error=None, n_impacts=0, modes=[],
                wall_time=time.perf_counter() - started)


def _progress(res: dict) -> None:
    t = res["task"]
    print(f"  [{res['wall_time']:5.1f} s] {t.preset:17s} {t.group:24s} {_val(t.value):>8s}  "
          f"{res['status']:12s} {res['gait']:20s} dy={_mm(res['dy_leap'])} mm", file=sys.stderr,
          flush=True)


# ----------------------------------------------------------------------------------------
# Formatting
# ----------------------------------------------------------------------------------------

def _ok(x) -> bool:
    return x is not None and isinstance(x, (int, float, np.floating)) and math.isfinite(x)


def _f(x, nd=3) -> str:
    if isinstance(x, (float, np.floating)) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.{nd}f}" if _ok(x) else "n/a"


def _g(x, nd=3) -> str:
    if isinstance(x, (float, np.floating)) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.{nd}g}" if _ok(x) else "n/a"


def _held(res: dict) -> float:
    """The stance friction ratio where F_n > 5 % of its peak (metrics' mu_required_held)."""
    h = res.get("mu_required_held", NAN)
    return h if _ok(h) else res["mu_required"]


def _mm(x, nd=2) -> str:
    return f"{1e3 * x:.{nd}f}" if _ok(x) else "n/a"


def _ms(x, nd=2) -> str:
    return f"{1e3 * x:.{nd}f}" if _ok(x) else "n/a"


def _pct(x, nd=0) -> str:
    return f"{100 * x:.{nd}f} %" if _ok(x) else "n/a"


def _val(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if isinstance(v, float) and math.isinf(v):
        return "inf"
    return f"{v:g}"


def _ratio(a, b) -> str:
    return f"{a / b:.3f}" if _ok(a) and _ok(b) and b != 0 else "n/a"


def table(header: list[str], rows: list[list[str]], align: str | None = None) -> str:
    align = align or ("l" + "r" * (len(header) - 1))
    sep = ["---:" if a == "r" else ":---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(sep) + " |"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


# ----------------------------------------------------------------------------------------
# Report sections
# ----------------------------------------------------------------------------------------

def closed_form_table(res: dict) -> str:
    d = res["detail"]
    cf = d["closed_form"]
    leaps = d["leaps"]
    p = preset(res["task"].preset)
    heads = ["quantity", "closed form"] + [f"leap {i + 1} (to {lp['wall']})" for i, lp in
                                           enumerate(leaps)] + ["steady mean"]

    def row(label, cf_val, vals, fmt, mean=None):
        if mean is None:
            ok = [v for v in vals if _ok(v)]
            mean = float(np.mean(ok)) if ok else NAN
        return [label, fmt(cf_val)] + [fmt(v) for v in vals] + [fmt(mean)]

    deps = [lp["dep"] or {} for lp in leaps]
    rows = [
        row("theta_trans: theta at the last departure (rad) [eq. 10]", cf["theta_trans"],
            [dp.get("theta", NAN) for dp in deps], _f),
        row("metrics.summarize theta_trans (rad)", NAN, [NAN] * len(leaps), _f,
            mean=res["theta_trans"]),
        row("hinge offset from channel centre at departure (mm) [eq. 10: 0]", 0.0,
            [dp.get("hinge_offset", NAN) for dp in deps], _mm),
        row("CoM speed away from the wall after departure (m/s) [eq. 4 v_x]", cf["v_x"],
            [dp.get("v_away", NAN) for dp in deps], _f),
        row("CoM upward speed after departure (m/s) [eq. 4 v_y]", cf["v_y"],
            [dp.get("v_up", NAN) for dp in deps], _f),
        row("airborne time, last departure to impact (ms) [eq. 8 T]", cf["flight_time"],
            [lp["airborne"] for lp in leaps], _ms),
        row("CoM horizontal travel in that flight (mm) [eq. 8: d - W/(2 cos theta)]", cf["dx"],
            [lp["com_travel"] for lp in leaps], _mm),
        row("CoM distance from the departure wall (mm) [W/(2 cos theta)]",
            p.robot.W / (2 * math.cos(cf["theta_trans"])),
            [dp.get("com_dist_wall", NAN) for dp in deps], _mm),
        row("CoM distance from the arrival wall at impact (mm) [eq. 8: 0]", 0.0,
            [lp["com_dist_arrival"] for lp in leaps], _mm),
        row("CoM rise in that flight (mm) [eq. 9 dy]", cf["dy"], [lp["final_rise"] for lp in leaps],
            _mm),
        row("dy_leap, impact to impact (mm) [eq. 9 dy]", cf["dy"], [lp["dy"] for lp in leaps], _mm,
            mean=res["dy_leap"]),
    ]
    return table(heads, rows)


def assumption_a_table(res: dict) -> str:
    rows = []
    for ph in res["detail"]["phases"]:
        where = (f"{ph['start_corner']} stance" if ph["kind"] == "contact"
                 else f"flight {ph['start_corner'].split('@')[1]} -> {ph['end_corner']}")
        rows.append([where, _ms(ph["duration"]), _f(ph["theta0"]), _f(ph["theta1"]),
                     _f(ph["dtheta"]), _f(ph["peak_theta_dot"], 2), _mm(ph["rise"])])
    return table(["phase (one steady period)", "duration (ms)", "theta start (rad)",
                  "theta end (rad)", "change of theta (rad)", "peak abs(theta_dot) (rad/s)",
                  "CoM rise (mm)"], rows)


def assumption_a_summary(res: dict) -> dict:
    ph = res["detail"]["phases"]
    st = [x for x in ph if x["kind"] == "contact"]
    fl = [x for x in ph if x["kind"] == "flight"]
    return dict(
        stance_dtheta=max((abs(x["dtheta"]) for x in st), default=NAN),
        stance_peak=max((x["peak_theta_dot"] for x in st), default=NAN),
        flight_dtheta=max((abs(x["dtheta"]) for x in fl), default=NAN),
        flight_peak=max((x["peak_theta_dot"] for x in fl), default=NAN),
        long_stance=max(st, key=lambda x: x["duration"]) if st else None)


def assumption_b_table(res: dict) -> str:
    rows = []
    bs = res["detail"]["body_still"]
    for dp in res["detail"]["departures"]:
        rows.append([f"{dp['kind']} {dp['corner']}", _f(dp["theta"]), _f(dp["phi"]),
                     _ms(dp["dt_phi0"]), _f(dp["ds_phi0"]), _f(dp["psi"]),
                     _f(dp["phi_dot"], 2), _f(dp["theta_dot"], 2)])
    rows.append(["closed form (eq. 10 theta, body still): paper's claim", "", _f(0.0), _ms(0.0),
                 _f(0.0), "", "", _f(0.0, 2)])
    rows.append(["same, with the bob's centripetal force (body still)", "", _f(bs["phi"]),
                 _ms(bs["dt"]), _f(bs["ds"]), "", "", _f(0.0, 2)])
    return table(["departure (one steady period)", "theta (rad)", "phi (rad)",
                  "t - t(phi=0) (ms)", "drive phase after phi=0 (rad)", "psi = theta+phi (rad)",
                  "phi_dot (rad/s)", "theta_dot (rad/s)"], rows)


def assumption_c_table(res: dict) -> str:
    rows = []
    for im in res["detail"]["impacts"]:
        rows.append([im["corner"], _f(im["theta"]),
                     f"{_f(im['thd_before'], 2)} -> {_f(im['thd_after'], 2)}",
                     _ratio(im["thd_after"], im["thd_before"]),
                     f"{_f(im['vcom_before'])} -> {_f(im['vcom_after'])}",
                     _ratio(im["vcom_after"], im["vcom_before"]),
                     f"{_f(im['vh_before'])} -> {_f(im['vh_after'])}",
                     _ratio(im["vh_after"], im["vh_before"]),
                     f"({_f(im['corner_vn'])}, {_f(im['corner_vt'])})",
                     _f(im["impulse_ratio"]), im["mode_after"].split("[")[0]])
    return table(["impact (one steady period)", "theta (rad)", "abs(theta_dot) before -> after (rad/s)",
                  "ratio", "CoM speed before -> after (m/s)", "ratio", "hinge speed before -> after (m/s)",
                  "ratio", "corner velocity before (normal, tangential) (m/s)",
                  "abs(J_t)/J_n", "then"], rows)


def liftoff_velocity_table(res: dict) -> str:
    cf = res["detail"]["closed_form"]
    rows = [["eq. (4) (phi_dot = A omega, theta = eq. 10, body still)", _f(cf["v_x"]), _f(cf["v_y"]),
             "0", "0", _f(cf["v_x"]), _f(cf["v_y"]), "0", "0"]]
    for dp in res["detail"]["departures"]:
        rows.append([f"{dp['kind']} {dp['corner']}", _f(dp["v_away"]), _f(dp["v_up"]),
                     _f(dp["vh_away"]), _f(dp["vh_up"]), _f(dp["bob_away"]), _f(dp["bob_up"]),
                     _f(dp["body_away"]), _f(dp["body_up"])])
        if dp["kind"] == "liftoff":
            rows.append(["  eq. (4) at this state (simulated phi_dot and theta)",
                         _f(dp["eq4_here_away"]), _f(dp["eq4_here_up"]), "", "", "", "", "", ""])
    return table(["CoM velocity at departure (m/s)", "v away from wall", "v up",
                  "hinge: away", "hinge: up", "bob term: away", "bob term: up", "body term: away",
                  "body term: up"], rows)


def height_table(res: dict) -> str:
    rows = []
    for i, lp in enumerate(res["detail"]["leaps"]):
        rows.append([f"leap {i + 1} (to {lp['wall']}, lands on {lp['corner']})", _mm(lp["dy"]),
                     _mm(lp["rise_flight"]), _mm(lp["rise_contact"]),
                     _mm(lp["rise_flight"] + lp["rise_contact"]), str(lp["n_flights"]),
                     _ms(lp["time_flight"]), _ms(lp["time_contact"])])
    sp = res["split"]
    rows.append(["steady mean (all steady leaps)", _mm(res["dy_leap"]), _mm(sp["flight"]),
                 _mm(sp["contact"]), _mm(sp["flight"] + sp["contact"]), "", "", ""])
    return table(["leap", "dy_leap (mm)", "rise in flight (mm)", "rise in stance + impact (mm)",
                  "sum (mm)", "flights", "time in flight (ms)", "time in contact (ms)"], rows)


def friction_table(res: dict) -> str:
    rows = []
    for ph in res["detail"]["phases"]:
        if ph["kind"] != "contact" or "Fn_peak" not in ph:
            continue
        rows.append([f"{ph['start_corner']} stance", _ms(ph["duration"]), _f(ph["Fn_peak"], 3),
                     _f(ph["ratio_at_peak"]), _f(ph["ratio_median"]), _pct(ph["frac_above1"]),
                     _ms(ph["above1_last"]), _ms(ph["above2_last"]), _f(ph["Ft_end"], 3),
                     _f(ph["weight"], 3), _f(ph["ay_end"], 1)])
    imps = res["detail"]["impacts"]
    return table(["stance", "duration (ms)", "peak F_n (N)", "abs(F_t)/F_n at peak F_n",
                  "median abs(F_t)/F_n", "share of stance above 1",
                  "last ms above 1", "last ms above 2", "F_t at lift-off (N)", "weight m g (N)",
                  "CoM a_y at lift-off (m/s^2)"], rows) + (
        "\n\nImpulse ratios abs(J_t)/J_n at the impacts: "
        + ", ".join(f"{im['corner']} {_f(im['impulse_ratio'])}" for im in imps)
        + f". metrics.summarize: mu_required = {_f(res['mu_required'], 2)}, mu_required_held = "
          f"{_f(_held(res), 2)}, mu_required_impact = {_f(res['mu_required_impact'])}.")


def phi0_table(res: dict) -> str | None:
    rows = []
    for ph in res["detail"]["phases"]:
        d = ph.get("phi0")
        if ph["kind"] != "contact" or not d:
            continue
        rows.append([f"{ph['start_corner']} stance", _ms(d["t_rel"]), _f(d["theta"]),
                     _f(d["Fn_hinge"], 2), _f(d["Fn_body"], 2), _f(d["Fn_bob_tangential"], 2),
                     _f(d["Fn_bob_centripetal"], 2), _f(d["Fn_sum"], 2), _f(d["Fn_recorded"], 2)])
    if not rows:
        return None
    return table(["stance", "phi = 0 at (ms after impact)", "theta (rad)", "m a_H (N)",
                  "body term (N)", "bob tangential (N)", "bob centripetal (N)", "sum = F_n (N)",
                  "F_n recorded (N)"], rows)


def sweep_table(results: dict, name: str) -> str:
    base = next(r for k, r in results.items() if k[0] == name and k[1] == "baseline")
    rows = []
    for group, values in GROUP_VALUES.items():
        for v in values:
            if group in BASE_VALUE and v == BASE_VALUE[group]:
                r = base
                note = "(baseline)"
            else:
                r = results[(name, group, v)]
                note = ""
            dy = r["dy_leap"]
            delta = (f"{1e3 * (dy - base['dy_leap']):+.2f}"
                     if _ok(dy) and _ok(base["dy_leap"]) and r is not base else "")
            sp = r["split"]
            msg = r["message"] if r["status"] != "completed" or not r["gait"].startswith("period") \
                else ""
            if r["status"] == "completed" and r["gait"] == "irregular":
                msg = f"no repeating gait within {LEAPS} leaps"
            if sp.get("slip"):
                note = (note + " corner slips").strip()
            rows.append([group, _val(v), r["status"], r["gait"], _mm(dy), delta,
                         _f(r["theta_trans"]), _f(sp.get("v_up", NAN)), _mm(sp["flight"]),
                         _mm(sp["contact"]), _g(r["mu_required"], 3), _g(_held(r), 3), note,
                         _short(msg)])
    return table(["generalisation", "value", "status", "gait", "dy_leap (mm)", "change (mm)",
                  "theta_trans (rad)", "v_up at departure (m/s)", "rise in flight (mm)",
                  "rise in contact (mm)", "mu_required", "mu_required_held", "note", "message"],
                 rows, align="lrllrrrrrrrrll")


def _short(msg: str, n: int = 170) -> str:
    msg = msg.replace("|", "/")
    return msg if len(msg) <= n else msg[: n - 3] + "..."


def sweep_sentences(results: dict, name: str, target: float | None) -> list[str]:
    """Which single changes move dy_leap up (and past a reference figure)."""
    base = next(r for k, r in results.items() if k[0] == name and k[1] == "baseline")
    b = base["dy_leap"]
    up, down, reach = {}, {}, {}
    for (pn, group, v), r in results.items():
        if pn != name or group == "baseline" or not _ok(r["dy_leap"]) or not _ok(b):
            continue
        if not r["gait"].startswith("period"):
            continue
        (up if r["dy_leap"] > b else down).setdefault(group, []).append((v, r["dy_leap"]))
        if target is not None and r["dy_leap"] >= target:
            reach.setdefault(group, []).append((v, r["dy_leap"]))
    fmt = lambda d: "; ".join(f"{g} (" + ", ".join(f"{_val(v)}: {_mm(y)} mm" for v, y in sorted(vs))
                              + ")" for g, vs in sorted(d.items()))
    out = [f"raise dy_leap above the baseline {_mm(b)} mm: {fmt(up) or 'none'}",
           f"lower it: {fmt(down) or 'none'}"]
    if target is not None:
        out.append(f"reach {_mm(target, 0)} mm or more: {fmt(reach) or 'none'}")
    return out


def mu_outcomes(results: dict, name: str) -> str:
    """'mu = 5: 11.90 mm, 2: ...' over the finite-mu rows of one preset."""
    parts = []
    for v in GROUP_VALUES["mu"]:
        r = results.get((name, "mu", v))
        if r is None:
            continue
        parts.append(f"{_val(v)}: " + (f"{_mm(r['dy_leap'])} mm" if r["gait"].startswith("period")
                                         and _ok(r["dy_leap"]) else (r["gait"] or r["status"])))
    return "mu = " + ", ".join(parts)


def crossing_value(results: dict, name: str, group: str, target: float) -> str:
    """Linear interpolation of the value of ``group`` at which dy_leap crosses ``target``."""
    base = next(r for k, r in results.items() if k[0] == name and k[1] == "baseline")
    pts = [(BASE_VALUE.get(group, NAN), base["dy_leap"])]
    for (pn, g, v), r in results.items():
        if pn == name and g == group and r["gait"].startswith("period") and _ok(r["dy_leap"]):
            pts.append((v, r["dy_leap"]))
    pts = sorted(p for p in pts if _ok(p[0]) or math.isinf(p[0]))
    for (v0, y0), (v1, y1) in zip(pts, pts[1:]):
        if math.isinf(v0) or math.isinf(v1):
            continue
        if (y0 - target) * (y1 - target) <= 0 and y1 != y0:
            return _g(v0 + (target - y0) * (v1 - v0) / (y1 - y0), 2)
    return "n/a"


# ----------------------------------------------------------------------------------------
# Figures
# ----------------------------------------------------------------------------------------

def make_figures(results: dict) -> list[str]:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: figures skipped", file=sys.stderr)
        return []
    IMG.mkdir(parents=True, exist_ok=True)
    made = []

    fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex="col")
    for j, name in enumerate(PRESETS):
        res = next(r for k, r in results.items() if k[0] == name and k[1] == "baseline")
        d = res.get("plot")
        if d is None:
            continue
        t = 1e3 * d["t"]
        for ax in axes[:, j]:
            c = d["contact"]
            edges = np.flatnonzero(np.diff(np.r_[0, c.astype(int), 0]))
            for a, b in zip(edges[::2], edges[1::2]):
                ax.axvspan(t[a], t[min(b, len(t) - 1)], color="0.88", lw=0)
        axes[0, j].plot(t, d["theta"], label="theta (body)")
        axes[0, j].plot(t, d["phi"], label="phi (pendulum, relative)")
        axes[0, j].axhline(0, color="k", lw=0.5)
        axes[0, j].set_ylabel("rad")
        axes[0, j].legend(loc="upper right", fontsize=8)
        axes[0, j].set_title(f"{name}: last {max(2, res['period'])} steady leaps (grey: contact)")
        axes[1, j].plot(t, 1e3 * d["comy"], color="C2")
        axes[1, j].set_ylabel("CoM height gain (mm)")
        axes[2, j].plot(t, d["Fn"], label="F_n (normal)")
        axes[2, j].plot(t, np.abs(d["Ft"]), label="abs(F_t) (tangential)")
        axes[2, j].set_ylabel("wall force (N)")
        axes[2, j].set_xlabel("time (ms)")
        axes[2, j].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    path = IMG / "closed-form-timeseries.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    made.append(path.name)

    groups = ["hinge_height", "I_p", "m_body", "mu", "e"]
    fig, axes = plt.subplots(1, len(groups), figsize=(15, 3.6), sharey=True)
    for ax, group in zip(axes, groups):
        values = GROUP_VALUES[group]
        for j, name in enumerate(PRESETS):
            ys, fail = [], []
            for i, v in enumerate(values):
                r = (next(r for k, r in results.items() if k[0] == name and k[1] == "baseline")
                     if v == BASE_VALUE[group] else results[(name, group, v)])
                ok = r["gait"].startswith("period") and _ok(r["dy_leap"])
                ys.append(1e3 * r["dy_leap"] if ok else np.nan)
                if not ok:
                    fail.append(i)
            x = np.arange(len(values)) + (j - 0.5) * 0.12
            ax.plot(x, ys, "o-", color=f"C{j}", label=name)
            ax.plot(x[fail], np.zeros(len(fail)), "x", color=f"C{j}", ms=9)
            cf = analytic.closed_form(preset(name)).dy
            ax.axhline(1e3 * cf, color=f"C{j}", ls=":", lw=1)
        ax.set_xticks(range(len(values)), [_val(v) for v in values], rotation=45)
        ax.set_xlabel(f"{group} ({GROUP_UNITS[group]})" if GROUP_UNITS[group] else group)
        ax.axhline(0, color="k", lw=0.5)
        if group == "e":
            ax.legend(fontsize=7, loc="upper right")
    axes[0].set_ylabel("dy_leap (mm)")
    axes[0].legend(fontsize=8, loc="upper left")
    fig.suptitle("dy_leap as each generalisation leaves the idealisation (dotted: eq. 9; "
                 "x at 0: no steady climb)", fontsize=10)
    fig.tight_layout()
    path = IMG / "closed-form-generalisations.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    made.append(path.name)
    return made


# ----------------------------------------------------------------------------------------
# The report
# ----------------------------------------------------------------------------------------

def _base(results, name):
    return next(r for k, r in results.items() if k[0] == name and k[1] == "baseline")


def event_log_gap(results: dict) -> list[str]:
    """Runs whose samples change contact state (stick <-> slip) where the event log has nothing."""
    return [f"`{k[0]}`, {k[1]} = {_val(k[2])}" for k, r in sorted(
        results.items(), key=lambda kv: (kv[0][0], kv[0][1], str(kv[0][2])))
        if r.get("n_unlogged", 0) > 0]


def problem_causes(results: dict) -> set[str]:
    return {c for c, _ in simulator_problems(results, with_cause=True)}


def simulator_problems(results: dict, with_cause: bool = False) -> list:
    """Runs that did not complete with a steady gait, grouped by cause, with a diagnosis.

    The diagnoses were made by hand for this report (the script only sorts the runs by
    status and message); a group is printed only when one of its runs occurs.
    """
    groups: dict[str, list[str]] = {}
    order = ["slip", "zeno", "loop", "fell0", "fell", "irregular", "other"]
    for (name, group, v), r in sorted(results.items(), key=lambda kv: (kv[0][0], kv[0][1],
                                                                          str(kv[0][2]))):
        if r["status"] == "completed" and r["gait"].startswith("period"):
            continue
        where = f"`{name}`, {group} = {_val(v)}: {r['status']}, `{r['message']}`"
        if r["status"] == "completed":
            cause = "irregular"
            where = f"`{name}`, {group} = {_val(v)}: {r['gait']}"
        elif r["status"] == "inconsistent" and group == "mu" and math.isfinite(v):
            cause = "slip"
        elif r["status"] == "chattering" and group.startswith("e"):
            cause = "zeno"
        elif r["status"] == "chattering":
            cause = "loop"
        elif r["status"] == "fell":
            cause = "fell0" if r.get("n_impacts", 0) == 0 else "fell"
            where += f" ({r.get('n_impacts', 0)} impacts)"
        else:
            cause = "other"
        groups.setdefault(cause, []).append(where)
    text = {
        "slip": (
            "**False Painleve inconsistency for finite mu below the impact's impulse ratio.** "
            "The no-slip impulse ratio of the impact exceeds mu, so the corner leaves the impact "
            "sliding. `contact.solve_contacts` then offers only (slide the same way, separate), "
            "and it rejects a slide whose tangential acceleration opposes the sliding velocity "
            "(`SLIP_UP and motion[1] < -atol` / `SLIP_DOWN and motion[1] > atol`). A decelerating "
            "slide is consistent Coulomb friction; that check belongs only to slip onset at zero "
            "tangential speed. The inconsistency is therefore spurious. At the paper-sim failure "
            "the sliding-down solution has F_n = 18.05 N and F_t = +5.42 N = 0.3 F_n, with normal "
            "acceleration 0 and tangential acceleration +15.1 m/s^2 (decelerating a 0.22 m/s "
            "slide); separating would drive the corner into the wall at 117 m/s^2. Finite mu below "
            "the impact ratio cannot be studied until this is fixed."),
        "zeno": (
            "**Zeno loop with restitution.** The bounces of one corner decay geometrically but "
            "never settle into stance. A released corner must re-penetrate `modes.GAP_MARGIN` = "
            "1e-12 m before its gap guard fires, which adds sqrt(2 a_n 1e-12) of approach speed "
            "(1.25e-5 m/s at a_n = 78 m/s^2); when e times that exceeds "
            "`tolerances.zeno_velocity` the corner is released again and again until the chatter "
            "detector stops the run. Raise `tolerances.zeno_velocity` (default 1e-4 m/s) past it."),
        "loop": (
            "**Zero-time lift-off loop, reported as chattering.** The 30 events are 'stick' "
            "events of one sticking corner at a single instant. There the stick solution's F_n "
            "reaches 0 while F_t does not: 0.249 N in the paper-sim hinge_height = 0.015 case, and "
            "-0.618 N in the paper-experiment m_body = 0.05 case, where the body is also wedged "
            "across the channel diagonal. The released corner would accelerate into the wall "
            "(a_n = -0.12 and -0.11 m/s^2), so separation is inconsistent: a Painleve-type state "
            "of mu = inf. At the guard's zero `solve_contacts` still accepts 'stick' (F_n of "
            "order 1e-14 N, inside its tolerance), so the mode is re-entered and the lift-off "
            "guard fires again at the same time. The consistent continuation, sliding in the "
            "large-mu limit (`MU_LIMIT`, F_n = 2e-5 and 6e-5 N > 0), is only tried when no "
            "candidate at all is found."),
        "fell0": (
            "**Falls without touching a wall (physical, start-dependent).** From the default "
            "start (released from rest at theta = 0 in mid-channel) no corner ever reaches a "
            "wall before the CoM has dropped `tolerances.fall_distance`: the swing the body "
            "gets in free fall from this start never brings a corner to a wall. This is a result "
            "of this start, not a crash; another start might climb."),
        "fell": (
            "**Falls after reaching the walls (physical).** The robot hits the walls but finds "
            "no climbing gait and drops `tolerances.fall_distance`."),
        "irregular": (
            f"**No repeating gait within {LEAPS} leaps (a result, not a failure).** The run "
            "completes, but `metrics.summarize` finds no period up to 8 leaps, so dy_leap is "
            "undefined."),
        "other": "**Other non-completed runs.**",
    }
    out = []
    for cause in order:
        if cause in groups:
            item = text[cause] + " Runs: " + "; ".join(groups[cause]) + "."
            out.append((cause, item) if with_cause else item)
    warned = []
    for k, r in sorted(results.items(), key=lambda kv: (kv[0][0], kv[0][1], str(kv[0][2]))):
        if not r.get("warnings"):
            continue
        note = ""
        if k[1] != "mu" and any("slip" in m for m in r.get("modes", [])):
            note = ("; slip modes appear although mu = inf, i.e. the solver's large-mu "
                    "(`MU_LIMIT` = 1e4) fallback for a Painleve-type stance, a stiff slide")
        warned.append(f"`{k[0]}`, {k[1]} = {_val(k[2])}: {r['status']}, {r['gait']} "
                      f"({'; '.join(r['warnings'])}{note})")
    if warned:
        item = ("**Numerical warnings during a run** (NumPy/SciPy `RuntimeWarning`s caught while "
                "simulating; the run's status is in section 5). Runs: " + "; ".join(warned) + ".")
        out.append(("warnings", item) if with_cause else item)
    gap = event_log_gap(results)
    if gap:
        item = ("**Stick/slip transitions missing from the event log.** Inside a stance the sample "
                "modes change (e.g. `stance[top-left@left:slip-]` -> `stick` -> `slip+`) at an instant "
                "with no event in the log; this study reads slip from the sample modes. "
                "Runs: " + "; ".join(gap) + ".")
        out.append(("eventlog", item) if with_cause else item)
    return out


def build_report(results: dict, figures: list[str], wall: float) -> str:
    sim, exp = _base(results, "paper-sim"), _base(results, "paper-experiment")
    P = analytic.PAPER_FIGURES
    for r in (sim, exp):
        if not (r.get("detail") or {}).get("ok"):
            raise RuntimeError(f"baseline {r['task'].preset} has no steady state: {r['message']}")
    ds, de = sim["detail"], exp["detail"]
    cfs, cfe = ds["closed_form"], de["closed_form"]
    As, Ae = assumption_a_summary(sim), assumption_a_summary(exp)
    dep_s = ds["leaps"][0]["dep"]
    lp_s = ds["leaps"][0]
    st_s = As["long_stance"]
    im_s = ds["impacts"][0]
    p_sim = preset("paper-sim")
    m_s = p_sim.robot.m_total
    g = p_sim.gravity.g_eff
    fl_s = [x for x in ds["phases"] if x["kind"] == "flight"][0]
    phi0 = st_s.get("phi0") or {}
    sens = 1.0 / (p_sim.robot.L * math.cos(dep_s["theta"]) - 0.5 * p_sim.robot.W * math.sin(dep_s["theta"]))
    # eq. (10) with the hinge where the simulation puts it
    R = math.hypot(p_sim.robot.L, 0.5 * p_sim.robot.W)
    th10_shift = (math.asin((0.5 * p_sim.channel.d - dep_s["hinge_offset"]) / R)
                  - math.atan2(0.5 * p_sim.robot.W, p_sim.robot.L))
    bs = ds["body_still"]
    T_s = lp_s["airborne"]
    ballistic = dep_s["v_up"] * T_s - 0.5 * g * T_s ** 2
    fr_s = [x for x in ds["phases"] if x["kind"] == "contact"][0]
    mu1 = results.get(("paper-sim", "mu", 1.0))
    mu2 = results.get(("paper-sim", "mu", 2.0))
    mu03 = results.get(("paper-sim", "mu", 0.3))
    hh5 = results.get(("paper-sim", "hinge_height", 0.005))
    ip5 = results.get(("paper-sim", "I_p", 5e-5))
    mb5 = results.get(("paper-sim", "m_body", 0.05))
    e01 = results.get(("paper-sim", "e", 0.1))
    mu1e = results.get(("paper-experiment", "mu", 1.0))
    e03e = results.get(("paper-experiment", "e", 0.3))
    ip_x = crossing_value(results, "paper-sim", "I_p", 0.012)
    disc_r = math.sqrt(float(ip_x) / (0.5 * p_sim.robot.m_p)) if ip_x != "n/a" else NAN
    lse = Ae["long_stance"]
    fr_e = [x for x in de["phases"] if x["kind"] == "contact" and "Fn_peak" in x
            and x["duration"] > 0.01]
    # hinge offset toward the wall at the stance's first instant (negative: beyond mid-channel)
    th0n = st_s["theta0"] * _side(st_s["wall"])
    hinge0 = (0.5 * p_sim.channel.d - p_sim.robot.L * math.sin(th0n)
              - 0.5 * p_sim.robot.W * math.cos(th0n))
    lines: list[str] = []
    w = lines.append

    w("# The paper's closed form against the full hybrid model")
    w("")
    w("*Generated by `examples/closed_form_study.py`; every number below is that script's output. "
      "Regenerate with*")
    w("")
    w("```")
    w(COMMAND)
    w("```")
    w("")
    w(f"*(about {wall / 60:.0f} min on 2 cores; `--no-doc` only prints). Runs: {LEAPS} leaps each "
      "from the preset's default start; steady state, dy_leap, theta_trans, flight_rise and "
      "mu_required as defined in `dynaclimb.analysis.metrics`; one steady period is dissected. The paper's "
      "figures appear only as references: nothing is tuned toward them.*")
    w("")
    w("## Summary")
    w("")
    w(f"- **paper-sim** climbs in a steady period-1 gait, touching only the two top corners, with "
      f"dy_leap = **{_mm(sim['dy_leap'])} mm** (eq. 9: {_mm(cfs['dy'])} mm; the paper's Working Model 2D: "
      f"{_mm(P['paper-sim']['dy_working_model'], 0)} mm). theta_trans = {_f(sim['theta_trans'])} rad is "
      f"close to eq. (10)'s {_f(cfs['theta_trans'])} rad, but the mechanism is not the closed form's: "
      f"the CoM **{'falls' if lp_s['final_rise'] < 0 else 'rises'} {_mm(abs(lp_s['final_rise']))} mm in "
      f"flight** and gains {_mm(lp_s['rise_contact'])} mm in stance. The impact gives the CoM its upward "
      f"speed ({_f(im_s['vcom_b'][1])} -> {_f(im_s['vcom_a'][1])} m/s); the stance then spends it; at "
      f"lift-off only {_f(dep_s['v_up'])} m/s is left, against eq. (4)'s {_f(cfs['v_y'])} m/s.")
    w(f"- Of the three assumptions, only \"rotation stops at impact\" holds: abs(theta_dot) falls to "
      f"{_ratio(im_s['thd_after'], im_s['thd_before'])} of its value, but the CoM keeps "
      f"{_ratio(im_s['vcom_after'], im_s['vcom_before'])} of its speed. The body turns "
      f"{_f(abs(st_s['dtheta']))} rad in stance (peak {_f(As['stance_peak'], 1)} rad/s against "
      f"{_f(As['flight_peak'], 1)} rad/s in flight). Lift-off comes {_ms(dep_s['dt_phi0'])} ms after "
      f"phi = 0 (phi = {_f(dep_s['phi'])} rad); about {_ms(bs['dt'])} ms of that delay comes from the "
      f"bob's centripetal force, even with the body held still.")
    w(f"- theta_trans agrees with eq. (10) because of geometry, not dynamics. With the top corner "
      f"pinned, theta depends only on the hinge's x, and at lift-off the hinge is "
      f"{_mm(dep_s['hinge_offset'])} mm from mid-channel (eq. 10 assumes 0). The flight is "
      f"{_ms(T_s)} ms long, not eq. (8)'s {_ms(cfs['flight_time'])} ms, because the CoM crosses "
      f"{_mm(lp_s['com_travel'], 1)} mm, not {_mm(cfs['dx'], 1)} mm.")
    w(f"- The no-slip gait's friction demand is not a property of the gait but of lift-off. At "
      f"lift-off F_n -> 0 while the wall still pulls the corner down with "
      f"{_f(abs(fr_s['Ft_end']), 2)} N, so abs(F_t)/F_n diverges: `metrics` reports mu_required = "
      f"{_f(sim['mu_required'], 2)}, and {_f(_held(sim), 2)} over the part of the stance where F_n "
      f"exceeds 5 % of its peak (mu_required_held), which is just where that floor cuts the "
      f"divergence. The ratio stays below 1 until {_ms(fr_s['above1_last'])} ms before the "
      f"{_ms(fr_s['duration'])} ms stance ends, and the impact needs "
      f"{_f(sim['mu_required_impact'])}. A finite mu lets the corner slide up the wall late in stance, "
      f"and dy_leap {'grows' if mu1 and mu1['dy_leap'] > sim['dy_leap'] else 'changes'}: mu = 2 gives {_mm(mu2['dy_leap']) if mu2 else 'n/a'} mm, mu = 1 gives "
      f"{_mm(mu1['dy_leap']) if mu1 else 'n/a'} mm.")
    w(f"- Toward the Working Model's 12 mm, one change at a time: hinge_height (12 mm at about "
      f"{crossing_value(results, 'paper-sim', 'hinge_height', 0.012)} m), the bob's own inertia I_p "
      f"(at about {ip_x} kg m^2), and finite friction "
      f"(mu near {crossing_value(results, 'paper-sim', 'mu', 0.012)}) each raise dy_leap. Body mass "
      f"lowers it ({_mm(mb5['dy_leap']) if mb5 else 'n/a'} mm at 0.05 kg), and so does restitution "
      f"({_mm(e01['dy_leap']) if e01 else 'n/a'} mm at e = 0.1). The paper does not give its Working "
      f"Model settings, so this is a list of candidates, not a fit.")
    w(f"- **paper-experiment** does not perform the closed form's gait. It settles into a period-2 "
      f"gait that touches all four corners: it lands on a bottom corner, rotates about it, and the "
      f"top corner strikes the same wall and launches the leap. This is close to the paper's "
      f"\"two-point\" motion for long pendulums (l_p = 0.12 m > L). dy_leap = "
      f"**{_mm(exp['dy_leap'])} mm** (eq. 9: {_mm(cfe['dy'])} mm; measured: "
      f"{_mm(P['paper-experiment']['dy_measured'], 0)} mm), and most of it is gained in flight "
      f"({_mm(exp['split']['flight'])} of {_mm(exp['dy_leap'])} mm per leap).")
    w(f"- The experiment's no-slip gait needs friction throughout its stances, not just near "
      f"lift-off: abs(F_t)/F_n is {' and '.join(_f(x['ratio_at_peak'], 1) for x in fr_e)} in its "
      f"two bottom-corner stances even at peak normal force. With mu = 1 the same preset climbs "
      f"{_mm(mu1e['dy_leap']) if mu1e else 'n/a'} mm per leap, and with e = 0.3 "
      f"{_mm(e03e['dy_leap']) if e03e else 'n/a'} mm. The paper's walls and balsa body have unknown "
      f"friction and restitution, so these are what the model gives, not a fit.")
    causes = problem_causes(results)
    short = {
        "slip": "a false Painleve \"inconsistent\" for finite mu below the impact's impulse ratio "
                "(a sign check rejects decelerating slip)",
        "zeno": "a Zeno loop with restitution (the 1e-12 m re-penetration margin against "
                "`zeno_velocity`), reported as chattering",
        "loop": "a zero-time lift-off loop, reported as chattering, where separation is "
                "inconsistent at F_n = 0",
        "eventlog": "stick/slip transitions missing from the event log",
        "warnings": "NumPy/SciPy overflow warnings inside a run",
    }
    found = [short[c] for c in ("slip", "zeno", "loop", "warnings", "eventlog") if c in causes]
    w("- Simulator problems met in this run (section 7, reported, not fixed here): "
      + ("; ".join(found) if found else "none beyond physical outcomes") + ".")
    w("")

    w("## 1. What is compared")
    w("")
    w("The closed form (paper section IV.C, `dynaclimb.model.analytic.closed_form`) makes three "
      "assumptions: the body stands still in stance, lift-off happens at phi = 0, and the impact "
      "stops the robot (centre of percussion). On top of them it takes the hinge at the bottom edge "
      "and at mid-channel at lift-off (eq. 10), the CoM velocity at lift-off from the pendulum alone "
      "(eq. 4), and a CoM that flies d - W/(2 cos theta) sideways (eq. 8) on a parabola (eq. 9). "
      "The full model (`dynaclimb.simulation.reference.simulate`) is exact rigid-body dynamics: the drive phi(t) = "
      "A sin(omega t) is prescribed, contacts are solved as complementarity problems, events are "
      "located by root finding, friction is unbounded and impacts are plastic by default.")
    w("")
    w("Signs are mirror-normalised. theta and phi are multiplied by +1 at the right wall and -1 at "
      "the left, so theta_trans > 0 means the body's top leans toward the wall it leaves. "
      "Velocities are split into \"away from the wall\" and \"up\". The *departure* of a leap is the "
      "last event before its landing after which the robot flies: a lift-off, or an impact that "
      "rebounds straight into flight. \"Contact\" means stance (one corner pinned) or any other "
      "contact mode.")
    w("")
    w("## 2. Closed form against the full model")
    w("")
    for res, cf in ((sim, cfs), (exp, cfe)):
        w(f"### {res['task'].preset}: gait {res['gait']}, {res['steady_leaps']} steady leaps, "
          f"contacts {', '.join(res['split'].get('corners', []))}")
        w("")
        w(closed_form_table(res))
        w("")
    w(f"The paper's own comparison for paper-sim was eq. (9) = {_mm(P['paper-sim']['dy_eq9'], 0)} mm "
      f"against Working Model's {_mm(P['paper-sim']['dy_working_model'], 0)} mm. In the exact model "
      f"eq. (9)'s parabola, evaluated with the simulated lift-off speed and flight time, is "
      f"v_y T - g T^2/2 = {_f(dep_s['v_up'])} x {_ms(T_s)} ms - {_mm(0.5 * g * T_s ** 2)} mm = "
      f"{_mm(ballistic)} mm. This matches the simulated flight rise of {_mm(lp_s['final_rise'])} mm. "
      "The flight itself is the free parabola of eqs. (5)-(6); what differs from the closed form is "
      "every input to it (lift-off velocity, start and end points, so the flight time), and the "
      "height gained outside the flight.")
    w("")

    w("## 3. How far the three assumptions hold (steady state)")
    w("")
    w("### (a) The body is still in stance")
    w("")
    for res in (sim, exp):
        w(f"**{res['task'].preset}**")
        w("")
        w(assumption_a_table(res))
        w("")
    w(f"In paper-sim the body turns {_f(abs(st_s['dtheta']))} rad during the "
      f"{_ms(st_s['duration'])} ms stance ({_f(st_s['theta0'])} -> {_f(st_s['theta1'])} rad, "
      f"rotating about the pinned top corner back toward upright). In flight it turns "
      f"{_f(abs(fl_s['dtheta']))} rad. \"Still\" holds only relative to the flight: the stance's "
      f"peak rate {_f(As['stance_peak'], 2)} rad/s is {_ratio(As['stance_peak'], As['flight_peak'])} of "
      f"the flight's {_f(As['flight_peak'], 2)} rad/s. That is not negligible, and it matters for "
      f"the lift-off velocity (section 6.1). In paper-experiment the body rotates "
      f"{_f(abs(lse['dtheta']))} rad in its longest stance ({lse['start_corner']}, "
      f"{_ms(lse['duration'], 1)} ms), at up to {_f(lse['peak_theta_dot'], 2)} rad/s; the flight's "
      f"peak is {_f(Ae['flight_peak'], 2)} rad/s. There the assumption fails outright.")
    w("")
    w("### (b) Lift-off at phi = 0")
    w("")
    for res in (sim, exp):
        w(f"**{res['task'].preset}**")
        w("")
        w(assumption_b_table(res))
        w("")
    w("The last two rows of each table are predictions at eq. (10)'s angle. The first is the "
      "paper's phi = 0. The second keeps the paper's \"body still\" premise but adds the bob's "
      "centripetal force, which is the correct lift-off condition for a body held still "
      "(`body_still_liftoff` in the script; section 6.3).")
    w("")
    dle = [x for x in de["departures"] if x["kind"] == "liftoff" and x["corner"].startswith("bottom")]
    w(f"In paper-sim, lift-off lags phi = 0 by {_ms(dep_s['dt_phi0'])} ms "
      f"({_f(dep_s['ds_phi0'])} rad of drive phase). In paper-experiment the bottom-corner lift-offs "
      f"come {' and '.join(_ms(-x['dt_phi0'], 1) for x in dle)} ms *before* phi = 0 (phi = "
      f"{' and '.join(_f(x['phi']) for x in dle)} rad). The top-corner strike that launches the leap "
      "happens almost exactly at phi = 0, with the body upright against the wall, but it is an "
      "impact, not the stance lift-off that eq. (4) describes.")
    w("")
    w("### (c) Velocities vanish at impact")
    w("")
    for res in (sim, exp):
        w(f"**{res['task'].preset}**")
        w("")
        w(assumption_c_table(res))
        w("")
    w(f"In paper-sim, rotation nearly stops ({_f(im_s['thd_before'], 1)} -> {_f(im_s['thd_after'], 2)} "
      f"rad/s), so the top corner is close to the centre of percussion for *rotation*. Translation "
      f"does not stop: the CoM keeps {_ratio(im_s['vcom_after'], im_s['vcom_before'])} of its speed "
      f"and the hinge {_ratio(im_s['vh_after'], im_s['vh_before'])}. The surviving CoM velocity points "
      f"up and away from the wall ({_f(im_s['vcom_a'][0])}, {_f(im_s['vcom_a'][1])}) m/s, and it is "
      f"what carries the climb (section 4).")
    w("")
    w("### Lift-off velocity: eq. (4) against the simulation, term by term")
    w("")
    w("v_CoM = v_H + (m_body/m) body_com theta_dot (cos theta, -sin theta) + (m_p/m) l_p psi_dot "
      "(cos psi, -sin psi), with psi = theta + phi. Eq. (4) keeps only the last term, with v_H = 0, "
      "psi = theta_trans and psi_dot = A omega (body still, phi = 0). Note that eq. (4) uses "
      "m_p/(m_b + m_p), which equals m_p/m only for a massless body.")
    w("")
    for res in (sim, exp):
        w(f"**{res['task'].preset}**")
        w("")
        w(liftoff_velocity_table(res))
        w("")

    w("## 4. Where the height is gained")
    w("")
    for res in (sim, exp):
        w(f"**{res['task'].preset}** (rise in flight = sum over the leap's flight phases, lift-off "
          "or rebound to the next impact; impacts do not move the robot, so the rest is gained in "
          "contact)")
        w("")
        w(height_table(res))
        w("")
    w(f"In paper-sim the closed form's picture is inverted. Eq. (9) credits the whole "
      f"{_mm(cfs['dy'])} mm to the flight, whereas the simulated flight loses "
      f"{_mm(abs(lp_s['final_rise']))} mm and the stance gains {_mm(lp_s['rise_contact'])} mm. In "
      f"paper-experiment the flights gain most of the height: g_eff = {_f(cfe['g_eff'], 3)} m/s^2 on "
      "the 0.1 rad incline hardly bends the parabola.")
    w("")

    w("## 5. Generalisations, one at a time")
    w("")
    w("Each row changes one parameter of the preset. m_body rows use body_com = L/2 and I_body = "
      "m_body (L^2 + W^2)/12, a uniform rectangle with the hinge at its bottom edge. Failed and "
      "non-steady runs are rows: their status and message are the simulator's. Eq. (9) ignores all "
      f"five parameters: it stays {_mm(cfs['dy'])} mm (paper-sim) and {_mm(cfe['dy'])} mm "
      "(paper-experiment) in every row.")
    w("")
    for name, target in (("paper-sim", P["paper-sim"]["dy_working_model"]),
                         ("paper-experiment", P["paper-experiment"]["dy_measured"])):
        w(f"### {name}")
        w("")
        w(sweep_table(results, name))
        w("")
        for sent in sweep_sentences(results, name, target if name == "paper-sim" else None):
            w(f"- {sent}")
        w("")
    if len(figures) > 1:
        w(f"![dy_leap against each generalisation](img/{figures[1]})")
        w("")
    w("**The Working Model 2D figure (12 mm).** Three single changes raise paper-sim's dy_leap "
      "to 12 mm and beyond. A raised hinge: hinge_height = 0.005 m gives "
      f"{_mm(hh5['dy_leap']) if hh5 else 'n/a'} mm, with 12 mm crossed near "
      f"{crossing_value(results, 'paper-sim', 'hinge_height', 0.012)} m. A bob with its own "
      f"inertia: I_p = 5e-5 kg m^2 gives {_mm(ip5['dy_leap']) if ip5 else 'n/a'} mm, with 12 mm "
      f"near {ip_x} kg m^2; a solid disc of the bob's 0.2 kg has I_p = m r^2/2, so that is a "
      f"disc of radius {_mm(disc_r, 0)} mm. Finite friction: mu = 1 gives "
      f"{_mm(mu1['dy_leap']) if mu1 else 'n/a'} mm, with 12 mm near mu = "
      f"{crossing_value(results, 'paper-sim', 'mu', 0.012)}. All three act mainly on the flight: "
      "they raise the CoM's upward speed at departure (the v_up column), so the flight rise "
      "turns positive. A rigid-body simulator such as Working Model 2D gives its bob a shape (so "
      "I_p > 0) and its contacts a finite friction coefficient, so two of these are plausible "
      "parts of the gap. Body mass and restitution move dy_leap the other way. The paper states "
      "none of these settings, so the gap is explained only as \"within what these parameters "
      "do\", and no value is adopted.")
    w("")
    both_inf = all(isinstance(r["mu_required"], float) and math.isinf(r["mu_required"])
                   for r in (sim, exp))
    w("**Friction.** The no-slip gait's mu_required is "
      + ("infinite in both presets (a corner lifts off with tangential force left)" if both_inf else
         f"{_f(sim['mu_required'], 2)} (paper-sim) and {_f(exp['mu_required'], 1)} (paper-experiment)")
      + f"; over the part of each stance with F_n above "
      f"5 % of its peak (mu_required_held) it is {_f(_held(sim), 2)} and {_f(_held(exp), 1)}. Those "
      f"held values are where the 5 % floor cuts a ratio that diverges at lift-off (section 6.4). The impacts need only "
      f"{_f(sim['mu_required_impact'])} and {_f(exp['mu_required_impact'])}. Between those bounds "
      f"the gaits differ. paper-sim's stance has abs(F_t)/F_n > 1 only over its last "
      f"{_pct(fr_s['frac_above1'])} ({_ms(fr_s['above1_last'])} ms before lift-off). "
      f"paper-experiment's bottom-corner stances have it above 1 over "
      + ("their whole duration" if all(x["frac_above1"] >= 0.995 for x in fr_e) else
         f"{' and '.join(_pct(x['frac_above1']) for x in fr_e)} of their time")
      + ", and "
      f"{' and '.join(_f(x['ratio_at_peak'], 2) for x in fr_e)} even at peak normal force "
      "(section 6.4). Below mu_required the corner slips in each stance (\"corner slips\" in the "
      "tables). Where the stick force points decides which way it slides. In paper-sim the wall "
      f"pulls the corner {'down' if fr_s['Ft_end'] < 0 else 'up'} late in stance "
      f"(F_t = {_f(fr_s['Ft_end'], 2)} N at lift-off), so with finite mu the corner slides "
      f"{'up' if fr_s['Ft_end'] < 0 else 'down'} and the robot climbs "
      f"{'more' if mu1 and mu1['dy_leap'] > sim['dy_leap'] else 'less'}. In paper-experiment the "
      f"wall holds the corner {'up' if fr_e and fr_e[0]['Ft_end'] > 0 else 'down'} throughout "
      f"(F_t = {' and '.join(_f(x['Ft_end'], 3) for x in fr_e)} N even at lift-off), so the corner "
      f"slides {'down' if fr_e and fr_e[0]['Ft_end'] > 0 else 'up'} and the robot climbs "
      f"{'less' if mu1e and mu1e['dy_leap'] < exp['dy_leap'] else 'more'}: "
      f"{mu_outcomes(results, 'paper-experiment')}. For paper-sim: "
      f"{mu_outcomes(results, 'paper-sim')}."
      + (" Below the impact ratio the corner leaves the impact sliding, and some runs stop with a "
         "spurious \"inconsistent\" status (section 7), so that range is not measured."
         if "slip" in causes else ""))
    w("")

    w("## 6. Why the numbers come out as they do")
    w("")
    w("Sections 6.1-6.4 are about paper-sim, the preset whose gait the closed form describes; "
      "6.5 is about paper-experiment.")
    w("")
    w("### 6.1 The CoM falls in flight and gains height in stance")
    w("")
    w(f"At impact the top corner strikes the wall moving {_f(-im_s['corner_vn'], 2)} m/s into it and "
      f"{_f(-im_s['corner_vt'], 2)} m/s {'down' if im_s['corner_vt'] < 0 else 'up'} along it. The "
      f"body is rotating at {_f(im_s['thd_before'], 1)} rad/s toward the wall, so the top corner "
      f"sweeps down the wall as it arrives. No-slip stops the corner in both directions, and the "
      f"wall's tangential impulse J_t = {_f(im_s['Jt'], 3)} N s (against J_n = {_f(im_s['Jn'], 3)} N s) "
      f"turns the CoM's vertical velocity from {_f(im_s['vcom_b'][1])} to {_f(im_s['vcom_a'][1])} m/s "
      f"(Delta v_y = J_t/m = {_f(im_s['Jt'] / m_s)} m/s). This is where the climb comes from: the "
      "impact converts the robot's sideways momentum and spin into upward motion.")
    w("")
    w(f"During the stance the CoM coasts up {_mm(lp_s['rise_contact'])} mm. The second half of the "
      f"stance brakes the rise: the wall's tangential force turns downward and reaches "
      f"{_f(fr_s['Ft_end'], 2)} N on the corner at lift-off (the weight is {_f(fr_s['weight'], 2)} N), "
      f"so the CoM decelerates at {_f(fr_s['ay_end'], 1)} m/s^2. By lift-off, v_y has dropped to "
      f"{_f(dep_s['v_up'])} m/s. The decomposition in section 3 gives two reasons for the gap to "
      f"eq. (4)'s {_f(cfs['v_y'])} m/s:")
    w("")
    w(f"- the hinge moves at {_f(abs(dep_s['vh_away']))} m/s "
      f"{'toward' if dep_s['vh_away'] < 0 else 'away from'} the wall and {_f(abs(dep_s['vh_up']))} m/s "
      f"{'down' if dep_s['vh_up'] < 0 else 'up'}, because the body still rotates about the pinned "
      f"corner at {_f(abs(dep_s['theta_dot']), 2)} rad/s. The whole mass shares that velocity, so it "
      f"adds {_f(dep_s['vh_up'])} m/s to the CoM's v_y. Eq. (4) assumes the hinge is still.")
    w(f"- the bob's upward term is {_f(dep_s['bob_up'])} m/s instead of eq. (4)'s {_f(cfs['v_y'])} m/s. "
      f"At lift-off the pendulum stands at psi = {_f(dep_s['psi'])} rad, nearer the vertical than "
      f"theta_trans, because lift-off comes after phi = 0; it also moves at psi_dot = "
      f"{_f(abs(dep_s['phi_dot'] + dep_s['theta_dot']), 1)} rad/s, not A omega = "
      f"{_f(p_sim.drive.A * p_sim.drive.omega, 1)} rad/s.")
    w("")
    w(f"With v_y = {_f(dep_s['v_up'])} m/s over T = {_ms(T_s)} ms, the parabola rises "
      f"{_mm(dep_s['v_up'] * T_s)} mm and gravity takes {_mm(0.5 * g * T_s ** 2)} mm, so the CoM ends "
      f"the flight {_mm(abs(ballistic))} mm {'lower' if ballistic < 0 else 'higher'}. The horizontal "
      f"speed, by contrast, is close to eq. (4) ({_f(dep_s['v_away'])} against {_f(cfs['v_x'])} m/s).")
    w("")
    w("### 6.2 theta_trans still lands near eq. (10)")
    w("")
    w(f"Eq. (10) is pure geometry: it is the angle at which the top corner touches the wall while "
      f"the hinge sits at mid-channel. In stance the top corner *is* pinned to the wall, so theta is "
      f"a function of the hinge's x alone, with d(theta)/d(x_H) = 1/(L cos theta - (W/2) sin theta) "
      f"= {_f(sens, 1)} rad/m. During the stance the hinge swings toward the wall and crosses the "
      f"centre line: it is {_mm(abs(hinge0))} mm from mid-channel on the "
      f"{'far' if hinge0 < 0 else 'wall'} side at impact, and {_mm(abs(dep_s['hinge_offset']))} mm "
      f"on the {'wall' if dep_s['hinge_offset'] > 0 else 'far'} side at lift-off. "
      f"Eq. (10) solved with that {_mm(dep_s['hinge_offset'])} mm offset gives {_f(th10_shift, 4)} rad, "
      f"exactly the simulated {_f(dep_s['theta'], 4)} rad. Any lift-off with the hinge within a few mm of the "
      f"centre lands within a few hundredths of a radian of eq. (10). Where in the stance lift-off "
      f"falls (section 6.3) decides the remaining {_f(cfs['theta_trans'] - dep_s['theta'])} rad. The "
      f"landing angle is {_f(lp_s['impact_theta'])} rad, not theta_trans: the body turns "
      f"{_f(abs(fl_s['dtheta']))} rad in flight.")
    w("")
    w("### 6.3 Lift-off is not at phi = 0")
    w("")
    w("The wall can only push, and gravity is vertical, so the normal force is the mass times the "
      "CoM's horizontal acceleration away from the wall: lift-off is the instant the CoM's sideways "
      "speed peaks. At phi = 0 the drive's acceleration phi_ddot vanishes, but that is not the "
      "CoM's horizontal acceleration. The bob still swings on its arc at psi_dot = theta_dot + "
      "phi_dot, and its centripetal acceleration l_p psi_dot^2 toward the hinge has a horizontal "
      "part, because the pendulum is tilted toward the wall. The body's own motion changes the "
      "balance again. "
      "Split at the phi = 0 instant:")
    w("")
    t0 = phi0_table(sim)
    if t0:
        w(t0)
        w("")
    if phi0:
        w(f"At phi = 0 the wall still pushes with {_f(phi0['Fn_recorded'], 2)} N. The terms add up "
          f"to it (sum {_f(phi0['Fn_sum'], 2)} N, from a spline of the samples). The bob's "
          f"centripetal term is {_f(phi0['Fn_bob_centripetal'], 2)} N. With phi_ddot = 0 its "
          f"tangential term comes only from the body's angular acceleration theta_ddot, and it "
          f"nearly cancels the centripetal term ({_f(phi0['Fn_bob_tangential'], 2)} N). What keeps "
          f"the wall loaded is the hinge's acceleration, {_f(phi0['Fn_hinge'], 2)} N, as the body "
          f"swings about the pinned corner. Holding the body still at eq. (10)'s angle leaves only "
          f"the bob's acceleration, and lift-off then moves to phi = {_f(bs['phi'])} rad, "
          f"{_ms(bs['dt'])} ms after phi = 0. The simulation lifts off at {_f(dep_s['phi'])} rad, "
          f"{_ms(dep_s['dt_phi0'])} ms after phi = 0. The paper's own premise, done exactly, "
          f"therefore already gives {_pct(bs['dt'] / dep_s['dt_phi0'])} of the delay; the body's "
          "motion, which the premise neglects, gives the rest.")
    w("")
    w("### 6.4 mu_required is large near lift-off")
    w("")
    w(friction_table(sim))
    w("")
    w(f"The tangential wall force is m (a_y + g) on the CoM's vertical motion, and it does not "
      f"vanish when the normal force does. At lift-off F_n = 0 while F_t = {_f(fr_s['Ft_end'], 2)} N "
      f"(the wall holds the corner down, braking the CoM at {_f(fr_s['ay_end'], 1)} m/s^2). The ratio "
      f"abs(F_t)/F_n therefore grows without bound in the last moments of every stance; it stays "
      f"above 1 for the final {_ms(fr_s['above1_last'])} ms and above 2 for the final "
      f"{_ms(fr_s['above2_last'])} ms of the {_ms(fr_s['duration'])} ms stance. `metrics` reports "
      f"mu_required = {_f(sim['mu_required'], 2)}; its held value {_f(_held(sim), 2)} is the ratio "
      f"at the floor F_n > 5 % of the peak "
      f"({_f(0.05 * fr_s['Fn_peak'], 2)} N), so it measures where the floor cuts the divergence, "
      f"not a friction the gait needs. Any finite mu lets the corner slip just before lift-off. "
      f"Earlier in the stance the ratio is modest: {_f(fr_s['ratio_at_peak'])} at peak F_n "
      f"({_f(fr_s['Fn_peak'], 1)} N), median {_f(fr_s['ratio_median'])}.")
    w("")
    w("With finite mu the corner slides late in stance (section 5). In paper-sim it slides up the "
      "wall, against the downward pull described above, so the robot leaves with more upward "
      "speed (the v_up column of section 5). Over the values tried, "
      f"{mu_outcomes(results, 'paper-sim')}; below {_f(sim['mu_required_impact'])} the impact "
      "itself slips too.")
    w("")
    w("paper-experiment's stances are friction-hungry from start to end. The wall carries the "
      "climb's vertical load through a small normal force:")
    w("")
    w(friction_table(exp))
    w("")
    w("### 6.5 The experiment preset: a different gait")
    w("")
    lpe = de["leaps"]
    imp_e = de["impacts"]
    w(f"With l_p = 0.12 m, nearly twice L, the paper itself expects the \"two-point\" motion of its "
      f"Fig. 3b rather than the purely dynamic one. The exact model settles into a period-2 version "
      f"of it. Each leap lands on the far wall's *bottom* corner (theta = "
      f"{', '.join(_f(lp['impact_theta']) for lp in lpe)} rad, leaning away from that wall). The "
      f"body rotates upright about that corner in a stance of "
      f"{' and '.join(_ms(x['duration'], 0) for x in de['phases'] if x['kind'] == 'contact' and x['duration'] > 0.01)} ms, "
      f"lifts off, and then its *top* corner strikes the same wall while the body is almost "
      f"flat against it (theta about 0). That impact reverses the CoM's sideways velocity and "
      f"launches the leap; it is the departure in section 2. The bottom-corner impacts stop the hinge "
      f"almost dead (hinge speed ratio "
      f"{', '.join(_ratio(i['vh_after'], i['vh_before']) for i in imp_e if i['corner'].startswith('bottom'))}), "
      f"though the CoM keeps "
      f"{', '.join(_ratio(i['vcom_after'], i['vcom_before']) for i in imp_e if i['corner'].startswith('bottom'))} "
      f"of its speed through the swinging bob. So the centre-of-percussion picture fits those "
      f"impacts better here, but the top-corner "
      f"kicks do not stop the robot (ratio "
      f"{', '.join(_ratio(i['vcom_after'], i['vcom_before']) for i in imp_e if i['corner'].startswith('top'))}). "
      f"The leap's height comes mostly from flight, since the incline's gravity is weak. Eq. (9) "
      f"({_mm(cfe['dy'])} mm) describes a gait this preset does not perform. The exact model's "
      f"{_mm(exp['dy_leap'])} mm is {_f(exp['dy_leap'] / P['paper-experiment']['dy_measured'], 1)} "
      f"times the measured {_mm(P['paper-experiment']['dy_measured'], 0)} mm, but it assumes "
      f"unbounded friction where its stances need abs(F_t)/F_n of "
      f"{' and '.join(_f(x['ratio_median'], 1) for x in fr_e)} (median). In section 5, finite "
      f"friction (mu = 1: {_mm(mu1e['dy_leap']) if mu1e else 'n/a'} mm) and restitution (e = 0.3: "
      f"{_mm(e03e['dy_leap']) if e03e else 'n/a'} mm) each bring it to the measured order. The "
      f"paper gives neither coefficient for its balsa body and walls, so this shows what the "
      f"missing physics can do; it is not a fit.")
    w("")
    if figures:
        w(f"![theta, phi, CoM height and wall force over two steady leaps](img/{figures[0]})")
        w("")

    w("## 7. Simulator problems met")
    w("")
    w("These come from `src/dynaclimb` and are reported, not fixed, here. Every affected run appears "
      "in section 5 with the simulator's own status and message.")
    w("")
    items = simulator_problems(results)
    for item in items:
        w(f"- {item}")
    if not items:
        w("- None: every run completed with a steady gait.")
    w("")
    w("## Appendix: definitions used by the script")
    w("")
    w("- Steady period: the last whole period of the gait found by `metrics.summarize` (period n "
      "leaps, judged on the mirror-normalised impact state).")
    w("- Phases: the intervals between consecutive events (impact, lift-off) of that period. "
      "Contact phases are stances; \"rise\" is the CoM height change from the phase's first to its "
      "last state.")
    w("- Impact ratios: abs(theta_dot), CoM speed and hinge speed just after over just before. "
      "The corner velocity is in the wall frame (normal into the channel, tangential up).")
    w("- Lift-off timing: t minus the nearest zero of phi(t), also as drive phase omega (t - t0).")
    w("- Friction profile: the wall force on the corner with the largest normal force, per sample. "
      "\"Last ms above 1\" is how long before lift-off abs(F_t)/F_n stays above 1.")
    w("")
    return "\n".join(lines) + "\n"


def print_tables(results: dict) -> None:
    for name in PRESETS:
        res = _base(results, name)
        print(f"\n=== {name}: {res['status']}, {res['gait']}, dy_leap = {_mm(res['dy_leap'])} mm, "
              f"theta_trans = {_f(res['theta_trans'])} rad, flight_rise = {_mm(res['flight_rise'])} mm, "
              f"liftoff_phi = {_f(res['liftoff_phi'])} rad, mu_required = {_f(res['mu_required'], 2)}, "
              f"mu_required_held = {_f(_held(res), 2)}")
        if res.get("analysis_error"):
            print(res["analysis_error"])
        d = res.get("detail") or {}
        if not d.get("ok"):
            print("  no steady-state analysis:", d.get("why", res["message"]))
            continue
        print(f"closed form: {d['closed_form']}")
        for title, fn in (("closed form vs full model", closed_form_table),
                          ("(a) body still in stance", assumption_a_table),
                          ("(b) lift-off at phi = 0", assumption_b_table),
                          ("(c) velocities at impact", assumption_c_table),
                          ("eq. (4) term by term", liftoff_velocity_table),
                          ("height gain split", height_table),
                          ("friction demand in stance", friction_table)):
            print(f"\n--- {name}: {title}\n{fn(res)}")
        t0 = phi0_table(res)
        if t0:
            print(f"\n--- {name}: normal force split at phi = 0\n{t0}")
    for name in PRESETS:
        print(f"\n--- {name}: generalisations one at a time\n{sweep_table(results, name)}")
    print("\n--- runs that did not complete with a steady gait")
    for item in simulator_problems(results):
        print(" -", item)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--no-doc", action="store_true", help="print only; do not write the doc")
    ap.add_argument("--no-figures", action="store_true", help="do not draw figures")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    tasks = all_tasks()
    print(f"{len(tasks)} runs of {LEAPS} leaps on {args.jobs} process(es)", file=sys.stderr)
    results = run_all(tasks, args.jobs)
    print_tables(results)
    wall = time.perf_counter() - t0
    if not args.no_doc:
        figures = [] if args.no_figures else make_figures(results)
        DOC.parent.mkdir(parents=True, exist_ok=True)
        DOC.write_text(build_report(results, figures, wall))
        print(f"\nwrote {DOC.relative_to(ROOT)}"
              + (f" and docs/img/{', docs/img/'.join(figures)}" if figures else ""))
    print(f"total wall time {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
