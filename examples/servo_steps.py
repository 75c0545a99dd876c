"""Why a servo drive integrates phi and phi_dot as its tracking errors: DOP853's steps.

paper-sim under the ideal motor's PD servo with the feed-forward, its loop at 1000 rad/s
(``benchmarks/bench_servo.py``'s design), runs four leaps on the compiled engine.  From two
of its recorded states -- just after a lift-off, and just after an impact -- the script
integrates one mode with scipy on the compiled engine's own fast-path vector field
(``compiled.servo.fast_derivative``, flight or the sticking corner):

* the flight Jacobian's eigenvalues beyond 1 1/s (the servo's fast closed-loop mode);
* DOP853's accepted steps, and their median and largest size, at rtol 1e-10 and atol
  1e-12 (the default tolerances), with phi and phi_dot integrated as they are and as the
  tracking errors e = phi - phi_ref, e_dot = phi_dot - phi_ref_dot (the engines' own
  coordinates, ``dynaclimb.simulation.error_coords``);
* the same flight with scipy's implicit Radau (its Jacobian by differences), in phi;
* each run's end state against DOP853 at rtol 1e-13 (largest difference over x, y, theta,
  phi and phi_dot).

A second table is on the samples recorded between step ends.  A PD servo without the
feed-forward (loop at 250 rad/s, N = 102, reflected inertia 0.0039 kg m^2, Coulomb joint
friction 0.125 N m) runs three leaps on the reference, whose flights take steps of up to
2 ms in the tracking errors.  Each flight piece (a flight between two of the run's mode
changes: a lift-off, a joint reversal, an impact) is integrated again from its recorded
start with DOP853 at the default tolerances, and its step ends and the run's sample times in
it are compared with the same piece at rtol 1e-13: the samples read from the dense output's
7th-order interpolant, and the samples by a DOP853 step of their own from the step's start
(what both engines record, ``error_coords._StateSolution.step_to``).  It gives the largest
error in theta_dot and phi_dot, and the mechanism's energy balance (kinetic with the rotor's,
plus potential, less the hinge's work since the piece's start).

A third table is on DOP853's rejected trial steps in e, over the same two modes: how many,
which entry of the state set each rejection (the largest term of the error norm), and that
entry's error scale atol + rtol |y| there.  It subclasses scipy's DOP853 at its private
``_estimate_error_norm`` (scipy as pinned in pyproject.toml).

It prints the tables docs/compiled-engine.md quotes.

Usage::

    OPENBLAS_NUM_THREADS=1 .venv/bin/python examples/servo_steps.py
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import DOP853, solve_ivp

from dynaclimb import params as P
from dynaclimb.actuator import tuning
from dynaclimb.simulation import simulate
from dynaclimb.simulation.error_coords import ErrorCoordinates
from dynaclimb.simulation.compiled import servo
from dynaclimb.simulation.compiled.kin import drive, energies
from dynaclimb.simulation.compiled.layout import pack

PHI, PHI_DOT = servo.PHI, servo.PHI_DOT
CASES = (("flight after a lift-off", 0.0125, False, 0, 0, 0.02),
         ("stance after an impact", 0.0348, True, 3, 1, 0.013))
"""(label, start time s, contact, corner, wall, duration s): the modes integrated."""


def design() -> P.ClimberParams:
    """paper-sim under the ideal motor's PD servo at 1000 rad/s with the feed-forward."""
    return tuning.with_servo(P.preset("paper-sim"), tuning.ideal_motor(100.0, 1e-3), 1000.0,
                             feed_forward=1.0)


def state_at(traj, t: float) -> tuple[float, np.ndarray]:
    """(the sample time, the 16-entry servo state there; the servo's own entries 0)."""
    k = int(np.searchsorted(traj.t, t))
    s = np.zeros(servo.N_STATE)
    s[0], s[1], s[2], s[PHI] = traj.q[k]
    s[3], s[4], s[5], s[PHI_DOT] = traj.qd[k]
    return float(traj.t[k]), s


def fields(Pv, contact, corner, wall, sign):
    """(f in phi, f in e, the map e -> phi): the mode's vector field in both coordinates."""
    def back(t, z):
        r, rd, _ = drive(Pv, t)
        s = np.array(z, dtype=float)
        s[PHI] += r
        s[PHI_DOT] += rd
        return s

    def f_e(t, z):  # fast_derivative takes e and e_dot (the integrator's coordinates)
        return np.array(servo.fast_derivative(Pv, contact, corner, wall, sign, t, z))

    def f_phi(t, s):
        r, rd, rdd = drive(Pv, t)
        z = np.array(s, dtype=float)
        z[PHI] -= r
        z[PHI_DOT] -= rd
        d = f_e(t, z)
        d[PHI] += rd
        d[PHI_DOT] += rdd
        return d

    return f_phi, f_e, back


def case_start(traj, Pv, t_start, contact, corner, wall):
    """A case's start from the run: (t0, its state s0, s0 in the tracking errors, the mode's
    fields as :func:`fields` gives them, the joint's direction s0's)."""
    t0, s0 = state_at(traj, t_start)
    r0, rd0, _ = drive(Pv, t0)
    z0 = s0.copy()
    z0[PHI] -= r0
    z0[PHI_DOT] -= rd0
    return t0, s0, z0, fields(Pv, contact, corner, wall, float(np.sign(s0[PHI_DOT])))


def jacobian(f, t, y):
    """The vector field's Jacobian by forward differences."""
    f0, J = f(t, y), np.zeros((y.size, y.size))
    for j in range(y.size):
        d = 1e-7 * max(1.0, abs(y[j]))
        yy = y.copy()
        yy[j] += d
        J[:, j] = (f(t, yy) - f0) / d
    return J


STATE_NAMES = ("x", "y", "theta", "x_dot", "y_dot", "theta_dot", "motor_work", "friction_work", "e",
               "e_dot", "e_int", "electric", "copper", "gear", "joint_friction", "current")
"""The integrated entries' names, phi and phi_dot as the tracking errors."""


class _TrialLog(DOP853):
    """scipy's DOP853, logging each trial step's error norm, the entry with the largest term
    in it, and that entry's scale."""

    trials: list = []

    def _estimate_error_norm(self, K, h, scale):
        norm = super()._estimate_error_norm(K, h, scale)
        err5, err3 = K.T @ self.E5 / scale, K.T @ self.E3 / scale
        den = np.hypot(err5, 0.1 * err3)
        term = err5 ** 2 / np.where(den > 0.0, den, 1.0)
        k = int(np.argmax(term))
        self.trials.append((norm, STATE_NAMES[k], scale[k]))
        return norm


def rejection_table(traj, Pv) -> None:
    """The third table: DOP853's rejected trials in e over the two modes of CASES."""
    print(f"\n{'mode (DOP853 in e)':<26}{'trials':>7}{'rejected':>9}  set by (count, median scale)")
    for label, t_start, contact, corner, wall, span in CASES:
        t0, s0, z0, (_, f_e, _) = case_start(traj, Pv, t_start, contact, corner, wall)
        _TrialLog.trials = []
        solver = _TrialLog(f_e, t0, z0, t0 + span, rtol=1e-10, atol=1e-12)
        while solver.status == "running":
            solver.step()
        rejected = [(name, sc) for norm, name, sc in _TrialLog.trials if norm >= 1.0]
        by = {n: [sc for m, sc in rejected if m == n] for n in sorted({m for m, _ in rejected})}
        said = ", ".join(f"{n} ({len(v)}, {np.median(v):.1e})" for n, v in by.items())
        print(f"{label:<26}{len(_TrialLog.trials):>7}{len(rejected):>9}  {said}")


def long_steps_design() -> P.ClimberParams:
    """A PD servo without the feed-forward and with Coulomb joint friction, loop at 250 rad/s."""
    p = tuning.with_servo(P.preset("paper-sim"), tuning.ideal_motor(102.0, 0.00390625), 250.0)
    return P.with_overrides(p, ["eta=1.0", "b=0.0", "tau_c=0.125", "feed_forward=0.0"])


def servo_state(traj, k: int) -> np.ndarray:
    """The 16-entry servo state of sample k."""
    s = np.zeros(servo.N_STATE)
    s[[0, 1, 2, PHI]] = traj.q[k]
    s[[3, 4, 5, PHI_DOT]] = traj.qd[k]
    s[6], s[7] = traj.motor_work[k], traj.friction_work[k]
    for j, name in enumerate(("e_int", "electric", "copper", "gear", "joint_friction", "current_state")):
        s[servo.E_INT + j] = traj.servo[name][k]
    return s


def flight_pieces(traj):
    """(first, last) sample indices of each flight piece: a segment starts and ends at a
    sample time recorded twice (the end of one segment and the start of the next)."""
    cut = [0] + [k + 1 for k in range(len(traj.t) - 1) if traj.t[k + 1] == traj.t[k]] + [len(traj.t)]
    flight = traj.modes.index("flight")
    return [(a, b - 1) for a, b in zip(cut[:-1], cut[1:]) if b - a > 2 and traj.mode[a + 1] == flight]


def sample_table() -> None:
    """The second table: samples from the dense output against samples stepped to."""
    p = long_steps_design()
    Pv = pack(p)
    traj = simulate(p, leaps=3, t_end=0.2, engine="reference")
    coords = ErrorCoordinates(p.drive)

    def balance(S):  # the mechanism's energy less the hinge's work, per column of S
        out = []
        for s in S.T:
            T, V = energies(Pv, s[0], s[1], s[2], s[PHI], s[3], s[4], s[5], s[PHI_DOT])
            out.append(T + servo.rotor_energy(Pv, s[5], s[PHI_DOT]) + V - s[6])
        return np.array(out)

    print(f"\nsamples between step ends: {long_steps_design.__doc__}")
    print(f"{'flight piece (s)':<20}{'steps':>6}{'largest h (ms)':>16}{'qd error: ends':>16}"
          f"{'dense':>9}{'stepped':>9}{'energy: dense (J)':>19}{'stepped':>9}")
    for a, b in flight_pieces(traj):
        t0, t1 = float(traj.t[a]), float(traj.t[b])
        sign = float(np.sign(traj.qd[(a + b) // 2, 3]))
        _, f_e, _ = fields(Pv, False, 0, 0, sign)
        z0 = coords.to_error(t0, servo_state(traj, a))
        sol = solve_ivp(f_e, (t0, t1), z0, method="DOP853", rtol=1e-10, atol=1e-12, dense_output=True)
        tight = solve_ivp(f_e, (t0, t1), z0, method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True)
        ts = traj.t[a + 1:b]
        truth = coords.from_error(ts, tight.sol(ts))
        dense = coords.from_error(ts, sol.sol(ts))
        in_state = coords.solution(sol, f_e)
        stepped = np.array([in_state.step_to(float(t)) for t in ts]).T
        ends = coords.from_error(sol.t, sol.y) - coords.from_error(sol.t, tight.sol(sol.t))
        qd = [5, PHI_DOT]
        e0 = balance(servo_state(traj, a)[:, None])[0]
        print(f"{f'{t0:.4f} - {t1:.4f}':<20}{sol.t.size - 1:>6}{np.diff(sol.t).max() * 1e3:>16.2f}"
              f"{np.abs(ends[qd]).max():>16.1e}{np.abs((dense - truth)[qd]).max():>9.1e}"
              f"{np.abs((stepped - truth)[qd]).max():>9.1e}{np.abs(balance(dense) - e0).max():>19.1e}"
              f"{np.abs(balance(stepped) - e0).max():>9.1e}")


def main() -> None:
    p = design()
    Pv = pack(p)
    traj = simulate(p, leaps=4, engine="compiled")
    t0, s0 = state_at(traj, CASES[0][1])
    f_phi, _, _ = fields(Pv, False, 0, 0, 1.0)
    mech = [0, 1, 2, 3, 4, 5, PHI, PHI_DOT, servo.E_INT]
    ev = np.linalg.eigvals(jacobian(f_phi, t0, s0)[np.ix_(mech, mech)])
    print("flight Jacobian, eigenvalues beyond 1 1/s:", np.round(ev[np.abs(ev) > 1.0], 1))
    print(f"{'mode':<26}{'integrator':<22}{'steps':>6}{'median h (ms)':>15}{'largest h (ms)':>16}"
          f"{'end vs rtol 1e-13':>19}")
    for label, t_start, contact, corner, wall, span in CASES:
        t0, s0, z0, (f_phi, f_e, back) = case_start(traj, Pv, t_start, contact, corner, wall)
        T = t0 + span
        ref = solve_ivp(f_phi, (t0, T), s0, method="DOP853", rtol=1e-13, atol=1e-15).y[:, -1]
        runs = [("DOP853, phi", f_phi, s0, "DOP853", False), ("DOP853, e", f_e, z0, "DOP853", True)]
        if not contact:
            runs.append(("Radau, phi", f_phi, s0, "Radau", False))
        for name, f, y0, method, in_e in runs:
            extra = {"jac": lambda t, y, f=f: jacobian(f, t, y)} if method == "Radau" else {}
            sol = solve_ivp(f, (t0, T), y0, method=method, rtol=1e-10, atol=1e-12, **extra)
            end = back(T, sol.y[:, -1]) if in_e else sol.y[:, -1]
            h = np.diff(sol.t) * 1e3
            err = np.max(np.abs(end - ref)[[0, 1, 2, PHI, PHI_DOT]])
            print(f"{label:<26}{name:<22}{h.size:>6}{np.median(h):>15.3f}{h.max():>16.3f}{err:>19.1e}")
    sample_table()
    rejection_table(traj, Pv)


if __name__ == "__main__":
    main()
