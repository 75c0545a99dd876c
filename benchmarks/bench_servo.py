"""Benchmark (not a test): a servo drive's leaps per second, compiled, reference and MuJoCo.

The design is paper-sim driven through a PD servo (``drive.kind = "servo"``) by the ideal
motor of :func:`dynaclimb.actuator.tuning.ideal_motor` (N = 100, reflected inertia 1e-3 kg
m^2: no loss, no limit), its loop placed at ``--wn`` rad/s (default 1000), with the
feed-forward (as ``tests/test_servo_drive.servo_design``) and without it (a pure PD servo).
Each runs

* on the compiled servo engine: ``simulate(p, leaps=--leaps, engine="compiled",
  record=False)``, best of ``--repeat``;
* on the reference: ``simulate(p, leaps=--ref-leaps, engine="reference", record=False)``;
* the pure PD servo also on MuJoCo: the servo-mode export of
  ``dynaclimb.export.mjcf.to_mjcf`` (with ``rotor_tendon=True``: the rotor's coupling to
  theta, which the model has), stepped from Python with ``ctrl = mjcf.servo_ctrl(servo,
  phi_ref, phi_ref_dot)`` before every ``mj_step``, leaps counted at contact onsets on
  alternate walls as ``bench_mujoco.py`` counts them, at MuJoCo's step ``--mj-dt``.  The
  export's actuator is the model's motor law exactly for this motor (eta = 1, no clip);
  the feed-forward design is not exported (its ctrl would need the free flight's inverse
  dynamics at every step).

Everything is single-threaded: run it with OPENBLAS_NUM_THREADS=1.  The table gives leaps
per second (CPU time of the process), microseconds per leap, the ratio to the compiled
engine, dy_leap (where the run has steady leaps to average: not the reference's few), and
for the dynaclimb engines the right-hand-side evaluations per leap and
the CPU time per evaluation; a last table times the compiled engine's kernels one by one
(one right-hand side on the fast path, the twelve stage sums of a step, a whole trial step
on the sticking stance -- its thirteen evaluations, sums and error norm --, the guards at a
step's end) -- where a leap's time goes.

``--tolerances`` adds a table of the compiled engine at looser integrator tolerances
(tolerances.rtol 1e-10, the default, 1e-8 and 1e-6, atol a hundredth of it): leaps per second,
evaluations per leap, and how far the impact times of 40 leaps move from the default's --
what the step count is spent on (the servo loop's transient, resolved to the tolerance).

Usage:  OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_servo.py [--wn 1000]
        [--leaps 1000] [--ref-leaps 6] [--mj-leaps 40] [--mj-dt 1.25e-5] [--repeat 5]
        [--no-mujoco] [--tolerances]
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

from dynaclimb import params as P
from dynaclimb.actuator import tuning
from dynaclimb.analysis.metrics import summarize
from dynaclimb.simulation import simulate


def design(wn: float, feed_forward: float) -> P.ClimberParams:
    """paper-sim under the ideal motor's PD servo at wn (module docstring)."""
    return tuning.with_servo(P.preset("paper-sim"), tuning.ideal_motor(100.0, 1e-3), wn,
                             feed_forward=feed_forward)


def run_engine(p: P.ClimberParams, engine: str, leaps: int, repeat: int) -> dict:
    """Best-of-``repeat`` CPU time of one unrecorded run, its leaps, evaluations and dy_leap."""
    best, traj = math.inf, None
    for _ in range(repeat):
        c0 = time.process_time()
        traj = simulate(p, leaps=leaps, engine=engine, record=False)
        best = min(best, time.process_time() - c0)
    n = int(traj.stats["leaps"])
    assert traj.stats["engine"] == engine, traj.stats.get("fallback_reason")
    return dict(engine=engine, leaps=n, cpu=best, nfev=int(traj.stats["nfev"]),
                dy=summarize(traj).dy_leap, status=traj.status.value)


def run_mujoco(p: P.ClimberParams, leaps: int, dt: float) -> dict:
    """The servo-mode export stepped for ``leaps`` leaps (or the time limit) at step dt."""
    import mujoco

    from dynaclimb.export import mjcf

    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from bench_mujoco import LeapCounter, plane_sides, steady_mean

    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(p, mjcf.MjcfSettings(timestep=dt, rotor_tendon=True)))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    sides = plane_sides(m)
    body = m.body("body").id
    sv, dr = p.servo, p.drive
    A, omega, phase = dr.A, dr.omega, dr.phase
    t_end = d.time + (leaps + 20) * 2 * math.pi / omega
    counter, prev, status = LeapCounter(leaps), 0, "time limit"
    sin, cos, ctrl = math.sin, math.cos, d.ctrl
    c0 = time.process_time()
    while d.time < t_end:
        arg = omega * d.time + phase
        ctrl[0] = mjcf.servo_ctrl(sv, A * sin(arg), A * omega * cos(arg))
        mujoco.mj_step(m, d)
        now = sides(d) if d.ncon else 0
        new, prev = now & ~prev, now
        if new and counter.onset(new, d.time - dt, float(d.subtree_com[body][2])):
            status = "completed"
            break
    cpu = time.process_time() - c0
    dys, times = counter.rises()
    dy = steady_mean(dys, times, len(dys) // 2, dt)[1]
    return dict(engine=f"mujoco {mujoco.__version__}, dt {dt:g} s", leaps=len(dys), cpu=cpu, nfev=0, dy=dy,
                status=status)


def kernel_times(p: P.ClimberParams, n: int = 200_000) -> list[tuple[str, float]]:
    """ns per call of the compiled engine's pieces of one step (module docstring)."""
    from numba import njit

    from dynaclimb.simulation.compiled import charts, integrate, rk, servo as sv
    from dynaclimb.simulation.compiled.layout import pack
    from dynaclimb.simulation.compiled.modeset import add_contact, new_mode

    # compiled as the engine's stage kernels are (jit.nrt_free_kernel): no reference counts
    @njit(_nrt=False)
    def rhs_loop(P_, y, n, contact, K):
        acc = 0.0
        for k in range(n):
            sv.fast_row(P_, contact, 1, 0, 1.0, 1e-7 * k, y, K, k % 16)
            acc += K[k % 16, 3]
        return acc

    @njit(_nrt=False)
    def stage_loop(y, n, K, yw):
        acc = 0.0
        for _ in range(n):
            for s in range(1, 13):
                rk.stage_input(y, K, s, 1e-4, yw)
            acc += yw[3]
        return acc

    @njit(_nrt=False)
    def trial_loop(P_, y, n, contact, K, yw, y_new):
        acc = 0.0
        for k in range(n):
            acc += integrate._servo_trial(P_, contact, 1, 0, 1.0, 0.01 + 1e-9 * k, 1e-3, y, K, yw, y_new,
                                          1e-10, 1e-12)
        return acc

    @njit(_nrt=False)
    def guard_loop(P_, y, n, md, cf, off, muted, out, ders, lam, vt):
        acc = 0.0
        for k in range(n):
            charts.servo_fast_guards(P_, md, cf, 1e-7 * k, y, off, muted, -1.0, out, ders, lam, vt, True,
                                     1, 1)
            acc += out[8]
        return acc

    P_ = pack(p)
    y = np.zeros(16)
    y[2], y[5], y[8], y[9] = 0.1, 3.0, 0.2, 10.0
    stance = new_mode()
    add_contact(stance, 3, 0)
    out = []
    # each kernel loop takes (its arguments before the count, the count, the rest)
    K, yw = np.ones((16, 16)), np.empty(16)
    cf = np.array([1.0, 0.0])
    guard_args = (stance, cf, np.zeros(8), np.zeros(4, dtype=np.bool_), np.empty(charts.N_GUARDS),
                  np.empty(charts.N_GUARDS), np.zeros((4, 2)), np.zeros(4))
    for label, fn, before, after in (("one right-hand side, flight", rhs_loop, (P_, y), (False, K)),
                                     ("one right-hand side, stance", rhs_loop, (P_, y), (True, K)),
                                     ("a step's twelve stage sums", stage_loop, (y,), (K, yw)),
                                     ("a whole trial step, stance", trial_loop, (P_, y),
                                      (True, K.copy(), yw, np.empty(16))),
                                     ("the guards at a step's end, stance", guard_loop, (P_, y), guard_args)):
        fn(*before, 10, *after)  # compiles
        c0 = time.process_time()
        fn(*before, n, *after)
        out.append((label, (time.process_time() - c0) / n * 1e9))
    return out


def table(header: list[str], rows: list[list[str]]) -> None:
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    print("  ".join(h.ljust(w) if i < 2 else h.rjust(w) for i, (h, w) in enumerate(zip(header, widths))))
    print("  ".join("-" * w for w in widths))
    for r in rows:
        print("  ".join(c.ljust(w) if i < 2 else c.rjust(w) for i, (c, w) in enumerate(zip(r, widths))))
    print()


TOLERANCES = (1e-10, 1e-8, 1e-6)
"""rtol of the --tolerances table (atol = rtol / 100, as the defaults 1e-10, 1e-12)."""


def tolerance_rows(wn: float, leaps: int, repeat: int) -> list[list[str]]:
    """The compiled engine at each of TOLERANCES: leaps/s, evaluations per leap, and the
    largest impact-time difference from the default tolerances over 40 leaps."""
    p0 = design(wn, 1.0)
    base = simulate(p0, leaps=40, record=False, engine="compiled").impacts()
    rows = []
    for rtol in TOLERANCES:
        p = p0.replace(rtol=rtol, atol=rtol / 100.0)
        simulate(p, leaps=1, engine="compiled", record=False)
        r = run_engine(p, "compiled", leaps, repeat)
        hits = simulate(p, leaps=40, record=False, engine="compiled").impacts()
        moved = max(abs(a.t - b.t) for a, b in zip(hits, base))
        rows.append([f"{rtol:g}", f"{r['leaps'] / r['cpu']:,.0f}", f"{r['nfev'] / r['leaps']:,.0f}",
                     f"{moved:.1e}"])
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wn", type=float, default=1000.0, help="the servo loop's frequency (rad/s)")
    # 1,000 leaps, best of 5: on the shared host the best of three 200-leap runs scattered by
    # some 4 % from one invocation to the next
    ap.add_argument("--leaps", type=int, default=1000, help="leaps of the compiled runs")
    ap.add_argument("--ref-leaps", type=int, default=6, help="leaps of the reference runs")
    ap.add_argument("--mj-leaps", type=int, default=40, help="leaps of the MuJoCo run")
    ap.add_argument("--mj-dt", type=float, default=1.25e-5, help="MuJoCo's step (s)")
    ap.add_argument("--repeat", type=int, default=5, help="compiled runs (the best counts)")
    ap.add_argument("--no-mujoco", action="store_true", help="leave MuJoCo out")
    ap.add_argument("--tolerances", action="store_true",
                    help="also the compiled engine at looser tolerances (module docstring)")
    args = ap.parse_args(argv)
    if os.environ.get("OPENBLAS_NUM_THREADS") != "1":
        print("note: OPENBLAS_NUM_THREADS is not 1; the runs may use more than one thread")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print(f"servo drive, ideal motor N = 100, reflected 1e-3 kg m^2, wn = {args.wn:g} rad/s; "
          f"load average {load:.2f} on {os.cpu_count()} cores; CPU time per run")
    rows = []
    for ff, label in ((1.0, "PD + feed-forward"), (0.0, "PD")):
        p = design(args.wn, ff)
        simulate(p, leaps=1, engine="compiled", record=False)  # loads the compiled kernels
        runs = [run_engine(p, "compiled", args.leaps, args.repeat),
                run_engine(p, "reference", args.ref_leaps, 1)]
        if ff == 0.0 and not args.no_mujoco:
            runs.append(run_mujoco(p, args.mj_leaps, args.mj_dt))
        base = runs[0]["cpu"] / runs[0]["leaps"]
        for r in runs:
            per = r["cpu"] / r["leaps"] if r["leaps"] else math.nan
            rows.append([label, r["engine"], str(r["leaps"]), f"{1 / per:,.0f}", f"{per * 1e6:,.0f}",
                         f"{per / base:,.1f}", f"{r['dy'] * 1e3:.4f}" if math.isfinite(r["dy"]) else "-",
                         f"{r['nfev'] / r['leaps']:,.0f}" if r["nfev"] else "-",
                         f"{r['cpu'] / r['nfev'] * 1e9:,.0f}" if r["nfev"] else "-"])
    table(["design", "engine", "leaps", "leaps / s", "us / leap", "x compiled", "dy_leap mm", "nfev / leap",
           "ns / nfev"], rows)
    table(["compiled kernel", "", "ns"], [[k, "", f"{v:.0f}"] for k, v in kernel_times(design(args.wn, 1.0))])
    if args.tolerances:
        table(["rtol (PD + feed-forward, compiled)", "leaps / s", "nfev / leap",
               "impact times moved, 40 leaps (s)"], tolerance_rows(args.wn, args.leaps, args.repeat))


if __name__ == "__main__":
    main()
