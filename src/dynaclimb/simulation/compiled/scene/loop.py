"""The scene engine's event loop: the reference's rules, on the compiled kernels.

It follows :func:`dynaclimb.simulation.reference.simulate` in an environment event for
event: a mode is integrated to its first guard zero by :func:`.segment.run_segment`, and
the guard's reset applied -- the impact problem with the pairs that join (closed pairs,
the struck pair, then every near guard within rules.TOUCH_GAP, by guard key), the
zeno_velocity rule, the force problem and the projection; at a lift-off, slip onset or
slip stop the force problem preferring the state crossed into, forbidding the state left
where the guard's zero changed nothing, muting a self-locking wedge's lift-off, and the
release of contacts whose force starts at zero and falls; at a feature change the pair's
new feature (an edge's end corner, an edge turned flush, the vertex or next segment past
a segment's end, a foot on the rod reaching the rod's end).  With the pendulum colliding,
a closed point bob also holds the rod's guards of its feature at zero (Scene.watching) and
the pendulum's impacts count no leaps.  Runs end as the reference's do (leaps, t_end,
fell, left_channel, jammed, chattering, max_events); heights are measured against gravity.

The bookkeeping between events (contact pairs as tuples, release offsets, mutes) is
Python; every number the physics needs (distances, pair kinematics, contact problems,
the integration with its guards and dip scan, the samples) comes from the kernels of this
package.  A decision too close to call (:func:`dynaclimb.model.rules.decide`'s band, a gap
within rules.TOUCH_BAND, a normal velocity within rules.ZENO_BAND of zeno_velocity) or
more than four contacts at once raises :class:`Unsupported` with a one-line reason.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np

from dynaclimb.model import kinematics as model
from dynaclimb.model import rules
from dynaclimb.model.contact import SEPARATE, SLIP_DOWN, SLIP_UP, STICK, ContactPoint
from dynaclimb.model.modes import mode_label
from dynaclimb.model.scene import corner_edges, in_notch, past_convex_end
from dynaclimb.model.drive import kink_after
from dynaclimb.simulation.compiled.layout import pack, set_drive
from dynaclimb.simulation.compiled.scene import dynamics as dyn
from dynaclimb.simulation.compiled.scene import geometry as geo
from dynaclimb.simulation.compiled.scene import pairs
from dynaclimb.simulation.compiled.scene import pendulum as pen
from dynaclimb.simulation.compiled.scene import segment as seg
from dynaclimb.simulation.compiled.scene.pack import BOB_R, LOCAL, PENDULUM, RESCAN, pack_scene
from dynaclimb.trajectory import Event, Status

__all__ = ["run", "Unsupported"]

_CODE = {STICK: int(rules.ContactState.STICK), SLIP_UP: int(rules.ContactState.SLIP_UP),
         SLIP_DOWN: int(rules.ContactState.SLIP_DOWN), SEPARATE: int(rules.ContactState.SEPARATE)}
_LABEL = {v: k for k, v in _CODE.items()}
_TOUCH_LO, _TOUCH_HI = rules.TOUCH_BAND
MAX_CONTACTS = 4


class Unsupported(RuntimeError):
    """A state the scene engine does not decide itself (the reference runs the run)."""


def _arrays(pairs):
    k = len(pairs)
    PI = np.zeros((k, 4), dtype=np.int64)
    PA = np.full(k, math.nan)
    for i, p in enumerate(pairs):
        PI[i] = p[:4]
        if len(p) > 4:
            PA[i] = p[4]
    return PI, PA


def _pair(r) -> tuple:
    body, side, kind, idx, ang = r
    if math.isnan(ang):
        return (int(body), int(side), int(kind), int(idx))
    return (int(body), int(side), int(kind), int(idx), float(ang))


_TWO_INT_KEYS = (geo.PEG, pen.BOB_WALL, pen.BOB_PEG, pen.ROD_PEG)
"""Guard kinds whose keys are (kind, index) in the reference (the rest: (kind, i, j))."""


def _key(g0, g1, g2) -> tuple:
    """The reference's guard key of a kernel's (kind, i, j) row."""
    return (int(g0), int(g1)) if g0 in _TWO_INT_KEYS else (int(g0), int(g1), int(g2))


def _guard_of(pair) -> tuple:
    """The guard key that watches a pair (Scene.guard_of)."""
    body, side, kind, idx = pair[:4]
    if body == pen.BOB:
        return (pen.BOB_PEG, idx) if kind == geo.PEG_KIND else (pen.BOB_WALL, side)
    if body == pen.ROD:
        return (pen.ROD_PEG, idx) if kind == geo.PEG_KIND else (pen.ROD_VERTEX, side, idx)
    return _key(*geo.guard_of(body, side, kind, idx))


def _g3(gk):
    return (gk[0], gk[1], gk[2] if len(gk) > 2 else -1)


class _Sim:
    """The compiled pieces of one run, with the reference ModeSystem's vocabulary."""

    def __init__(self, params):
        self.p = params
        self.P = pack(params)
        self.E = pack_scene(params)
        self.robot = params.robot
        self.drive = params.drive
        self.tol = params.tolerances
        self.mu = float(params.contact.mu)
        self.e = float(params.contact.e)
        self.period = 2 * math.pi / self.drive.omega
        self.force_scale = rules.scales(self.robot, self.drive, params.gravity.g_eff)[0]
        self.painleve = 0
        self.near: list[tuple] = []
        self.q_scan = np.zeros(4)
        self.pendulum = bool(self.E[13][PENDULUM])
        self.point_bob = self.E[13][BOB_R] == 0.0

    def rescan_at(self, q):
        self.q_scan = np.array(q, dtype=float)
        keys = geo.near_features(self.E, float(q[0]), float(q[1]))
        if self.pendulum:
            keys = np.concatenate([keys, pen.near_features(self.P, self.E, float(q[0]), float(q[1]))])
        self.near = [_key(a, b, c) for a, b, c in keys]
        self.near_rows = np.array([_g3(gk) for gk in self.near], dtype=np.int64).reshape(-1, 3)
        self.near_index = {gk: i for i, gk in enumerate(self.near)}
        self.near_gap_rows = np.column_stack([np.full(len(self.near), seg.GAP, dtype=np.int64),
                                              self.near_rows])

    def near_values(self, q) -> np.ndarray:
        """Every near guard's value at q, in ``self.near``'s order (one kernel call)."""
        out = np.empty(len(self.near))
        pairs.guard_values(self.P, self.E, float(q[0]), float(q[1]), float(q[2]), float(q[3]), self.near_rows,
                           out)
        return out

    def guard_value(self, q, gk) -> float:
        return pairs.guard_value(self.P, self.E, float(q[0]), float(q[1]), float(q[2]), float(q[3]), *_g3(gk))

    def resolve(self, q, gk, qd=None) -> tuple:
        has = qd is not None
        v = qd if has else (0.0, 0.0, 0.0, 0.0)
        return _pair(pairs.resolve(self.P, self.E, float(q[0]), float(q[1]), float(q[2]), float(q[3]),
                                   float(v[0]), float(v[1]), float(v[2]), float(v[3]), has, *_g3(gk)))

    def kin(self, q, qd, pair):
        J, vel, bias = np.empty((2, 4)), np.empty(2), np.empty(2)
        ang = pair[4] if len(pair) > 4 else math.nan
        pairs.kinematics(self.P, self.E, float(q[0]), float(q[1]), float(q[2]), float(q[3]),
                         np.asarray(qd, dtype=float), *pair[:4], ang, J, vel, bias)
        return J, vel, bias

    def pair_gap(self, q, pair) -> float:
        return self.guard_value(q, _guard_of(pair))

    def world_force(self, q, pair, lam):
        ang = pair[4] if len(pair) > 4 else math.nan
        nx, ny, tx, ty = pairs.world_frame(self.P, self.E, float(q[0]), float(q[1]), float(q[2]), float(q[3]),
                                           *pair[:4], ang)
        return np.array([lam[0] * nx + lam[1] * tx, lam[0] * ny + lam[1] * ty])

    def watching(self, pair) -> set:
        """The guards a closed pair holds at zero (Scene.watching): its own, and for a point
        bob the rod's guard of the feature it touches too (the rod's end touches it)."""
        out = {_guard_of(pair)}
        body, side, kind, idx = pair[:4]
        if body == pen.BOB and self.point_bob:
            if kind == geo.VTX:
                out.add((pen.ROD_VERTEX, side, idx))
            elif kind == geo.SEG:
                out |= {(pen.ROD_VERTEX, side, idx), (pen.ROD_VERTEX, side, idx + 1)}
            else:
                out.add((pen.ROD_PEG, idx))
        return out

    def watched(self, pair_keys) -> set:
        """The guards the closed pairs hold at zero (none of them is listed)."""
        return set().union(*(self.watching(k) for k in pair_keys))

    def no_slip(self, pair) -> bool:
        return bool(pairs.no_slip(self.E[13], pair[0], pair[2]))

    def names(self, pair):
        return model.BODY_FEATURES[pair[0]], model.WALLS[pair[1]]

    def full_state(self, t, s):
        phi, phid, phidd = self.drive.phi(t)
        return (np.array([s[0], s[1], s[2], phi]), np.array([s[3], s[4], s[5], phid]), phidd)

    def touching(self, q, within) -> dict:
        values = self.near_values(q)
        return {self.near[i]: float(values[i]) for i in np.flatnonzero(np.abs(values) <= within)}

    def touching_pairs(self, q, within, resolve=False) -> dict:
        found = self.touching(q, within)
        if not resolve:
            return found
        return {self.resolve(q, gk): v for gk, v in found.items()}

    def joining(self, q, contacts, struck) -> list[tuple]:
        out = [cp.key for cp in contacts]
        if struck not in out:
            out.append(struck)
        watched = self.watched(out)
        values = self.near_values(q)
        for i in np.flatnonzero((np.abs(values) > _TOUCH_LO) & (np.abs(values) <= _TOUCH_HI)):
            if self.near[i] not in watched:
                raise Unsupported("at an impact a gap lies within the band around rules.TOUCH_GAP "
                                  "(who joins is too close to call)")
        for gk in sorted(self.touching(q, rules.TOUCH_GAP)):
            if gk in watched:
                continue
            pair = self.resolve(q, gk)
            if pair not in out:
                out.append(pair)
        return out

    def _solve(self, q, qd, phidd, pairs, previous, forbid, impulse, e):
        if len(pairs) > MAX_CONTACTS:
            raise Unsupported(f"more than {MAX_CONTACTS} contact pairs at once")
        PI, PA = _arrays(pairs)
        prev = np.array([_CODE[previous[p]] if p in previous else -1 for p in pairs], dtype=np.int64)
        forb = np.array([_CODE[forbid[p]] if p in forbid else -1 for p in pairs], dtype=np.int64)
        states = np.empty(len(pairs), dtype=np.int64)
        z = np.empty(5 + 2 * len(pairs))
        out, painleve = dyn.solve(self.P, self.E, np.asarray(q, float), np.asarray(qd, float), float(phidd),
                                  PI, PA, prev, forb, np.bool_(impulse), self.mu, float(e), states, z)
        if out == dyn.AMBIGUOUS:
            raise Unsupported("a contact sign test is within its tolerance band (rules.decide)")
        if out != dyn.OK:
            return None
        if painleve:
            self.painleve += 1
        k = len(pairs)
        closed = [i for i in range(k) if states[i] != _CODE[SEPARATE]]
        lam = z[5:5 + 2 * k].reshape(k, 2)
        contacts = tuple(ContactPoint(pairs[i][0], pairs[i][1], _LABEL[int(states[i])], tuple(pairs[i][2:]))
                         for i in closed)
        return contacts, z[:4].copy(), float(z[4]), lam[closed].copy()

    def solve_force(self, q, qd, phidd, pairs, previous, forbid=None):
        return self._solve(q, qd, phidd, pairs, previous, forbid or {}, False, 0.0)

    def solve_impulse(self, q, qd, pairs, previous):
        return self._solve(q, qd, 0.0, pairs, previous, {}, True, self.e)

    def mode_forces(self, q, qd, phidd, contacts):
        PI, PA = _arrays([c.key for c in contacts])
        st = np.array([_CODE[c.state] for c in contacts], dtype=np.int64)
        z = np.empty(5 + 2 * len(contacts))
        dyn.mode_dynamics(self.P, self.E, np.asarray(q, float), np.asarray(qd, float), float(phidd), PI, PA,
                          st, self.mu, z)
        k = len(contacts)
        return z[:4], float(z[4]), z[5:5 + 2 * k].reshape(k, 2)

    def project(self, q, qd, contacts):
        PI, PA = _arrays([c.key for c in contacts])
        st = np.array([_CODE[c.state] for c in contacts], dtype=np.int64)
        k = len(contacts)
        z = np.empty(5 + 2 * k)
        dyn.project(self.P, self.E, np.asarray(q, float), np.asarray(qd, float), PI, PA, st, self.mu, z)
        return z[:4].copy(), float(z[4]), z[5:5 + 2 * k].reshape(k, 2)

    def com_height(self, q) -> float:
        return seg.height(self.P, self.E[13], float(q[0]), float(q[1]), float(q[2]), float(q[3]))

    def missed_message(self, q, closed, t):
        values = self.near_values(q)
        for i in np.flatnonzero(values < -self.tol.penetration):
            gk, v = self.near[i], float(values[i])
            if gk not in closed:
                body, wall = self.names(self.resolve(q, gk))
                return rules.message_missed_contact(body, _where(gk, wall), -v, t)
        return None

    def start_refusal(self, q):
        self.rescan_at(q)
        worst, where = 0.0, None
        for gk in self.near:
            v = self.guard_value(q, gk)
            if v < -self.tol.penetration and v < worst:
                worst, where = v, gk
        if where is None:
            return None
        env = self.p.environment.name if self.p.environment is not None else "parallel"
        body, wall = self.names(self.resolve(q, where))
        return rules.message_bad_start_env(body, _where(where, wall), -worst, env)

    # -- the guards of a mode (SceneModes.guards' order) ------------------------------------
    def guards(self, contacts, release_gaps, muted, y_com0):
        # the near features' gap guards, in their order, as arrays (a long wall has hundreds),
        # less those the closed pairs hold at zero (Scene.watching)
        keep = np.ones(len(self.near), dtype=bool)
        for gk in self.watched([cp.key for cp in contacts]):
            i = self.near_index.get(gk)
            if i is not None:
                keep[i] = False
        gap_off = np.zeros(len(self.near))
        for gk, gap in release_gaps.items():
            i = self.near_index.get(gk)
            if i is not None:
                gap_off[i] = max(0.0, -gap) + rules.GAP_MARGIN
        gaps = np.flatnonzero(keep)
        kinds, GI, GF = _Kinds(self.near, gaps), [], []
        keys = [cp.key for cp in contacts]
        for i, cp in enumerate(contacts):
            if cp.key in muted:
                continue
            kinds.append(("liftoff", i))
            GI.append((seg.LIFT, i, 0, 0))
            GF.append((0.0, 0.0, 0.0))
            for how, row in _feature_guards(cp, keys):
                kinds.append(("feature_change", i, how))
                GI.append((row[0], i, row[1], 0))
                GF.append((0.0, 0.0, 0.0))
            if cp.state == STICK and math.isfinite(self.mu) and not self.no_slip(cp.key):
                kinds.append(("slip_onset", i))
                GI.append((seg.ONSET, i, 0, 0))
                GF.append((0.0, 0.0, 0.0))
            elif cp.state in (SLIP_UP, SLIP_DOWN):
                kinds.append(("slip_stop", i))
                GI.append((seg.STOP, i, 0, 0))
                GF.append((1.0 if cp.state == SLIP_UP else -1.0, 0.0, 0.0))
        kinds.append(("fall",))
        GI.append((seg.FALL, 0, 0, 0))
        GF.append((y_com0 - self.tol.fall_distance, 0.0, 0.0))
        top = self.p.channel.height
        if math.isfinite(top):
            kinds.append(("top",))
            GI.append((seg.TOP, 0, 0, 0))
            GF.append((top, 0.0, 0.0))
        if self.E[13][LOCAL]:
            kinds.append(("rescan",))
            GI.append((seg.RESCAN, 0, 0, 0))
            GF.append((self.E[13][RESCAN], self.q_scan[0], self.q_scan[1]))
        gap_GF = np.zeros((len(gaps), 3))
        gap_GF[:, 0] = gap_off[gaps]
        GI = np.concatenate([self.near_gap_rows[gaps], np.array(GI, dtype=np.int64).reshape(-1, 4)])
        return kinds, GI, np.concatenate([gap_GF, np.array(GF, dtype=float).reshape(-1, 3)])


class _Kinds:
    """The guards' kinds in the kernel's row order: ("gap", *key) for each near feature kept
    (made when asked: a long wall's hundreds are rarely read), then the others, appended."""

    def __init__(self, near, gaps):
        self.near, self.gaps, self.others = near, gaps, []

    def append(self, kind: tuple) -> None:
        self.others.append(kind)

    def __getitem__(self, j: int) -> tuple:
        if j < len(self.gaps):
            return ("gap",) + self.near[self.gaps[j]]
        return self.others[j - len(self.gaps)]


def _feature_guards(cp, keys) -> list[tuple]:
    """(how, (guard type, edge)) of a contact's feature-change guards (SceneModes'
    _feature_guards), the mode's pairs ``keys`` beside it: a sliding corner or bob reaching
    its segment's end (unless it sits in a notch, :func:`scene.in_notch`), a foot on the rod
    reaching the rod's end, an edge's touching point reaching a corner, an edge turning
    flush onto the peg a corner sits on."""
    body, kind = cp.corner, cp.feature[0]
    if kind == geo.SEG and in_notch(cp.key, keys):
        return []
    sliding_on_segment = kind == geo.SEG and cp.state != STICK
    if body == pen.BOB:
        return [("segment_end", (seg.SEGEND, 0))] if sliding_on_segment else []
    if body == pen.ROD:
        return [("rod_end", (seg.RODEND, 0))]
    if body < 4 and sliding_on_segment:
        return [("segment_end", (seg.SEGEND, 0))]
    if body >= 4:
        return [("edge_end", (seg.EDGEEND, 0))]
    if kind == geo.PEG_KIND:
        return [(edge, (seg.FLUSH, edge)) for edge in corner_edges(body)]
    return []


_PEG_GUARDS = (geo.PEG, pen.BOB_PEG, pen.ROD_PEG)


def _where(guard, wall):
    return f"peg {guard[1]}" if guard[0] in _PEG_GUARDS else f"the {wall} wall"


class _Run:
    def __init__(self, sim, t, q, qd, record, y_com0):
        self.sim, self.t, self.q, self.qd = sim, t, q, qd
        self.record = record
        self.y_com0 = y_com0
        self.contacts = ()
        self.w_motor = self.w_fric = self.loss = 0.0
        self.n_leaps = 0
        self.last_impact_wall = None
        self.nfev = 0
        self.status = Status.COMPLETED
        self.message = ""
        self.wedged_since = None
        self.s_ev = None
        self.label = "flight"
        self.modes: list[str] = []
        self.events: list[Event] = []
        self.event_times: list[float] = []
        self.still_t, self.still_n = 0.0, 0  # feature changes in a row at one instant
        self.painleve_marks: list[int] = []
        self.release_gaps: dict = {}
        self.muted: set = set()
        self.rows: list[np.ndarray] = []
        self.row_modes: list[int] = []

    def fail(self, status, message):
        self.status, self.message = status, message

    def mode_index(self, label):
        if label not in self.modes:
            self.modes.append(label)
        return self.modes.index(label)

    def mark_painleve(self):
        self.painleve_marks.extend([self.sim.painleve] * (len(self.events) - len(self.painleve_marks)))


def _start_contacts(run):
    sim, q = run.sim, run.q
    pairs0 = list(sim.touching_pairs(q, sim.tol.penetration, resolve=True))
    if pairs0:
        imp = sim.solve_impulse(q, run.qd, pairs0, {})
        if imp is None:
            run.fail(Status.INCONSISTENT, "no consistent contact state at the start")
        else:
            run.qd = run.qd + imp[1]
            sol = sim.solve_force(q, run.qd, sim.drive.phi(run.t)[2], [c.key for c in imp[0]], {})
            if sol is None:
                run.fail(Status.INCONSISTENT, "no consistent contact state at the start")
            else:
                run.contacts = sol[0]
                run.qd = _enter_mode(sim, q, run.qd, run.contacts)[0]
                if run.contacts and len({c.wall for c in run.contacts}) == 1:
                    run.last_impact_wall = run.contacts[0].wall
    run.release_gaps = sim.touching_pairs(q, 1e-9)


def _segment(run, t_end):
    sim, tol, contacts = run.sim, run.sim.tol, run.contacts
    label = mode_label(contacts)
    run.label = label
    mi = run.mode_index(label)
    closed = sim.watched([c.key for c in contacts])
    if len({c.wall for c in contacts}) == 2:
        run.wedged_since = run.t if run.wedged_since is None else run.wedged_since
    else:
        run.wedged_since = None
    t_stop, jam_deadline = t_end, None
    if run.wedged_since is not None:
        jam_deadline = run.wedged_since + tol.jam_time * sim.period
        t_stop = min(t_stop, jam_deadline)
    t_kink = kink_after(sim.drive, run.t)
    t_stop = min(t_stop, t_kink)
    kinds, GI, GF = sim.guards(contacts, run.release_gaps, run.muted, run.y_com0)
    s0 = np.array([*run.q[:3], *run.qd[:3], run.w_motor, run.w_fric])
    PI, PA = _arrays([c.key for c in contacts])
    st = np.array([_CODE[c.state] for c in contacts], dtype=np.int64)
    t_seg = run.t
    out = seg.run_segment(sim.P, sim.E, float(run.t), s0, float(t_stop), PI, PA, st, sim.mu, GI, GF,
                          sim.period / rules.DIP_GRID)
    outcome, t_ev, j, s_ev, nfev, TO, TE, YO, HS, FD = out
    run.nfev += nfev
    if outcome == seg.FAILED:
        run.fail(Status.SOLVER_ERROR, f"integrator failed in {label}: the step size became too small")
        return None
    if run.record:
        dt = tol.sample_dt
        k0 = math.floor(t_seg / dt) + 1
        k1 = math.ceil(t_ev / dt)
        times = np.array([t_seg] + [k * dt for k in range(k0, k1)] + [t_ev])
        rows = np.empty((len(times), 24))
        seg.samples(sim.P, sim.E, TO, TE, YO, HS, FD, times, t_ev, s_ev, PI, PA, st, sim.mu, 0.0, run.loss,
                    rows)
        run.rows.append(rows)
        run.row_modes.append(mi)
    run.t = float(t_ev)
    run.q, run.qd, _ = sim.full_state(run.t, s_ev)
    run.w_motor, run.w_fric = float(s_ev[6]), float(s_ev[7])
    run.s_ev = s_ev
    if j < 0 and run.t >= t_kink:
        # the drive's blend ended: the same mode goes on, its release offsets kept
        message = sim.missed_message(run.q, closed, run.t)
        if message:
            run.fail(Status.LEFT_CHANNEL, message)
            return None
        return ("drive_kink",)
    run.release_gaps = {}
    if j >= 0 and kinds[j][0] == "rescan":
        sim.rescan_at(run.q)
    message = sim.missed_message(run.q, closed, run.t)
    if message:
        run.fail(Status.LEFT_CHANNEL, message)
        return None
    if j < 0:
        if jam_deadline is not None and run.t >= jam_deadline - 1e-12:
            run.fail(Status.JAMMED, rules.message_jammed(label, run.wedged_since, tol.jam_time))
        return None
    return kinds[j]


def _enter_mode(sim, q, qd, contacts):
    if not contacts:
        return qd, 0.0, 0.0
    dqd, tau, lam = sim.project(q, qd, contacts)
    mid = qd + 0.5 * dqd
    loss = -sum(float(l @ sim.kin(q, mid, c.key)[1]) for c, l in zip(contacts, lam))
    return qd + dqd, tau, loss


def _enter(run, new_contacts, qd):
    if new_contacts != run.contacts:
        run.muted = set()
    run.contacts = new_contacts
    run.qd = qd
    run.mark_painleve()


def _on_gap(run, kind, struck=None, leaving=None):
    sim, tol, q, qd = run.sim, run.sim.tol, run.q, run.qd
    if struck is None:
        struck = sim.resolve(q, tuple(kind[1:]), qd)
    w = struck[1]
    q_before, qd_before = q.copy(), qd.copy()
    contacts = run.contacts
    previous = {cp.key: cp.state for cp in contacts}
    pairs = sim.joining(q, contacts, struck)
    vn = sim.kin(q, qd, struck)[1][0]
    zeno = tol.zeno_velocity
    if abs(vn + zeno) <= rules.ZENO_BAND * zeno:
        raise Unsupported("a contact began at nearly zeno_velocity (impact or touchdown: too close to call)")
    imp = sim.solve_impulse(q, qd, pairs, previous)
    if imp is None:
        return run.fail(Status.INCONSISTENT, f"impact at t={run.t:.6g} s: no consistent contact state")
    i_contacts, dqd, i_tau, i_lam = imp
    qd_after = qd + dqd
    qd_mid = 0.5 * (qd + qd_after)
    impact_loss = 0.0
    total_impulse = np.zeros(2)
    for cp, lam in zip(i_contacts, i_lam):
        impact_loss -= float(lam @ sim.kin(q, qd_mid, cp.key)[1])
        if cp.key == struck:
            total_impulse = sim.world_force(q, struck, lam)
    run.w_motor += i_tau * qd[3]
    run.loss += impact_loss
    keep = []
    for pair in pairs:
        vn_after = sim.kin(q, qd_after, pair)[1][0]
        if abs(vn_after - zeno) <= rules.ZENO_BAND * zeno + 1e-12:
            raise Unsupported("after an impact a contact leaves at nearly zeno_velocity (too close to call)")
        if vn_after <= zeno:
            keep.append(pair)
        else:
            run.release_gaps[_guard_of(pair)] = sim.pair_gap(q, pair)
    states = {cp.key: cp.state for cp in i_contacts}
    if leaving is not None:
        # a corner that slid off a segment's end into a concave vertex leaves that segment
        # when it can (the two segments nearly in line); in a true notch it stays on both
        states[leaving] = SEPARATE
    qd = qd_after
    sol_f = sim.solve_force(q, qd, sim.drive.phi(run.t)[2], keep, states)
    if sol_f is None:
        return run.fail(Status.INCONSISTENT, f"after impact at t={run.t:.6g} s: no consistent contact state")
    new_contacts = sol_f[0]
    kept_now = {cp.key for cp in new_contacts}
    for pair in pairs:
        if pair not in kept_now and _guard_of(pair) not in run.release_gaps:
            run.release_gaps[_guard_of(pair)] = sim.pair_gap(q, pair)
    qd, rest_tau, rest_loss = _enter_mode(sim, q, qd, new_contacts)
    run.w_motor += rest_tau * qd[3]
    run.loss += rest_loss
    true_impact = vn < -zeno
    run.events.append(Event(run.t, "impact" if true_impact else "touchdown", *sim.names(struck),
                            tuple(q_before), tuple(qd_before), tuple(q), tuple(qd),
                            tuple(total_impulse), float(i_tau + rest_tau), impact_loss + rest_loss,
                            mode_label(new_contacts)))
    if true_impact and struck[0] < pen.BOB:
        # a leap is the body's, wall to wall: the pendulum's impacts are none
        if run.last_impact_wall is not None and w != run.last_impact_wall:
            run.n_leaps += 1
        run.last_impact_wall = w
    run.event_times.append(run.t)
    _enter(run, new_contacts, qd)


def _release_falling(run, pairs, prefer, sol_f, forbid=None):
    """reference._release_falling: the reset's exclusion ``forbid`` kept in every solve."""
    sim, q, qd = run.sim, run.q, run.qd
    h = rules.FORCE_PROBE * sim.period
    phidd = sim.drive.phi(run.t)[2]
    phidd_later = sim.drive.phi(run.t + h)[2]
    band = rules.START_BAND * sim.force_scale
    for _ in pairs:
        if sol_f is None:
            return sol_f
        contacts = sol_f[0]
        qdd, _, lam = sim.mode_forces(q, qd, phidd, contacts)
        _, _, lam_later = sim.mode_forces(q + h * qd, qd + h * qdd, phidd_later, contacts)
        for i in range(len(contacts)):
            if abs(lam[i, 0] - band) <= 1e-3 * band:
                raise Unsupported("a contact's force at a reset lies at the band of rules.lifts_at_once")
        falling = [cp.key for i, cp in enumerate(contacts)
                   if rules.lifts_at_once(lam[i, 0], lam_later[i, 0], sim.force_scale)]
        if not falling:
            return sol_f
        prefer = {**prefer, **{pair: SEPARATE for pair in falling}}
        sol_f = sim.solve_force(q, qd, phidd, pairs, prefer, forbid=forbid)
    return sol_f


def _on_contact(run, kind):
    sim, q, qd, contacts = run.sim, run.q, run.qd, run.contacts
    phidd = sim.drive.phi(run.t)[2]
    previous = {cp.key: cp.state for cp in contacts}
    pairs = [cp.key for cp in contacts]
    cp_ev = contacts[kind[1]]
    pair_ev = cp_ev.key
    prefer = dict(previous)
    if kind[0] == "liftoff":
        prefer[pair_ev] = SEPARATE
    elif kind[0] == "slip_onset":
        _, qd_, _ = sim.full_state(run.t, run.s_ev)
        lam_t = sim.mode_forces(q, qd_, phidd, contacts)[2][kind[1], 1]
        prefer[pair_ev] = SLIP_DOWN if lam_t > 0 else SLIP_UP
    else:
        prefer[pair_ev] = STICK
    sol_f = sim.solve_force(q, qd, phidd, pairs, prefer)
    forbid = None
    if sol_f is not None and sol_f[0] == contacts:
        if len({cp.wall for cp in contacts}) == 2 and kind[0] == "liftoff":
            run.muted.add(pair_ev)
        else:
            forbid = {pair_ev: cp_ev.state}
            sol_f = sim.solve_force(q, qd, phidd, pairs, prefer, forbid=forbid)
    sol_f = _release_falling(run, pairs, prefer, sol_f, forbid)
    if sol_f is None:
        return run.fail(Status.INCONSISTENT,
                        f"at t={run.t:.6g} s in {run.label}: no consistent contact state")
    new_contacts = sol_f[0]
    qd, rest_tau, rest_loss = _enter_mode(sim, q, qd, new_contacts)
    run.w_motor += rest_tau * qd[3]
    run.loss += rest_loss
    kept = {cp.key for cp in new_contacts}
    after = mode_label(new_contacts)
    for cp in contacts:
        if cp.key not in kept:
            run.release_gaps[_guard_of(cp.key)] = sim.pair_gap(q, cp.key)
            run.events.append(Event(run.t, "liftoff", *sim.names(cp.key), tuple(q), tuple(qd), tuple(q),
                                    tuple(qd), mode_after=after))
    for cp in new_contacts:
        if previous.get(cp.key) not in (None, cp.state):
            run.events.append(Event(run.t, "stick" if cp.state == STICK else "slip", *sim.names(cp.key),
                                    tuple(q), tuple(qd), tuple(q), tuple(qd), mode_after=after))
    run.event_times.append(run.t)
    _enter(run, new_contacts, qd)


def _changed_pair(run, cp, how):
    sim, q = run.sim, run.q
    key = cp.key
    x, y, th, phi = float(q[0]), float(q[1]), float(q[2]), float(q[3])
    ang = key[4] if len(key) > 4 else math.nan
    if how == "rod_end":
        new = _pair(pen.rod_end_pair(sim.P, sim.E, x, y, th + phi, *key[1:4], ang))
        return (None if new[0] == pen.NO_PAIR else new), False
    if how == "edge_end":
        c = geo.booked_corner(sim.P, sim.E, x, y, th, *key[:4], ang)
        new = (int(c),) + key[1:]
        if new[2] == geo.VTX and cp.state != STICK:
            return None, False
        return new, False
    if how == "segment_end":
        kind, idx, struck = pairs.segment_end_pair(sim.P, sim.E, x, y, th, phi, key[0], key[1], key[3])
        new = (key[0], key[1], int(kind), int(idx))
        return past_convex_end(new, key[3], th, sim.E[1][key[1], key[3]]), bool(struck)
    return (4 + how,) + key[1:], False


def _on_feature_change(run, kind):
    sim, q, qd, contacts = run.sim, run.q, run.qd, run.contacts
    i = kind[1]
    old = contacts[i]
    new_key, struck = _changed_pair(run, old, kind[2])
    if struck:
        return _on_gap(run, None, struck=new_key, leaving=old.key)
    pairs = [cp.key for cp in contacts]
    previous = {cp.key: cp.state for cp in contacts}
    if new_key is None:
        del pairs[i]
        run.release_gaps[_guard_of(old.key)] = sim.pair_gap(q, old.key)
    else:
        pairs[i] = new_key
        previous.setdefault(new_key, old.state)
    sol_f = sim.solve_force(q, qd, sim.drive.phi(run.t)[2], pairs, previous)
    if sol_f is None:
        return run.fail(Status.INCONSISTENT,
                        f"at t={run.t:.6g} s in {run.label}: no consistent contact state")
    qd, rest_tau, rest_loss = _enter_mode(sim, q, qd, sol_f[0])
    run.w_motor += rest_tau * qd[3]
    run.loss += rest_loss
    kept = {c.key for c in sol_f[0]}
    for cp in contacts:
        if cp is not old and cp.key not in kept:
            run.release_gaps[_guard_of(cp.key)] = sim.pair_gap(q, cp.key)
    if new_key is None:
        run.events.append(Event(run.t, "liftoff", *sim.names(old.key), tuple(q), tuple(qd), tuple(q),
                                tuple(qd), mode_after=mode_label(sol_f[0])))
        run.event_times.append(run.t)
    _enter(run, sol_f[0], qd)


def _ends_after_event(run, leaps):
    tol = run.sim.tol
    n_window = int(tol.chatter_impacts)
    times = run.event_times
    if len(times) >= n_window and times[-1] - times[-n_window] < tol.chatter_window:
        run.fail(Status.CHATTERING, rules.message_chattering(n_window, times[-1] - times[-n_window], run.t,
                                                             mode_label(run.contacts)))
        return True
    if len(run.events) >= tol.max_events:
        run.fail(Status.MAX_EVENTS, rules.message_max_events(len(run.events), run.t))
        return True
    return leaps is not None and run.n_leaps >= leaps


def run(params, leaps, t_end, record, drive=None):
    """One run in the environment: the _Run with its events, samples and status; ``drive``
    a drive segment in place of ``params.drive`` (:mod:`dynaclimb.model.drive`).
    Raises :class:`Unsupported` for a state too close to call, ParameterError for a bad start."""
    from dynaclimb.params import ParameterError

    sim = _Sim(params)
    t, q, qd = rules.start_state(params)
    if drive is not None:
        sim.drive = drive
        set_drive(sim.P, drive)
        q[3] = drive.phi(t)[0]
    refusal = sim.start_refusal(q)
    if refusal:
        raise ParameterError(refusal)
    if t_end is None:
        t_end = rules.default_t_end(params, leaps)
    wall_clock = _time.perf_counter()
    r = _Run(sim, t, q, qd, record, sim.com_height(q))
    sim.rescan_at(q)
    _start_contacts(r)
    while r.status is Status.COMPLETED and r.t < t_end:
        kind = _segment(r, t_end)
        if kind is None:
            break
        if kind[0] in ("rescan", "drive_kink"):
            continue
        if kind[0] == "feature_change":
            _on_feature_change(r, kind)
            if r.status is Status.COMPLETED and rules.still_changes(r):
                r.fail(Status.INCONSISTENT, rules.message_still(r.still_n, r.t,
                                                                 mode_label(r.contacts)))
                break
            continue
        if kind[0] == "gap":
            _on_gap(r, kind)
        elif kind[0] in ("liftoff", "slip_onset", "slip_stop"):
            _on_contact(r, kind)
        elif kind[0] == "fall":
            r.fail(Status.FELL, rules.message_fell(sim.tol.fall_distance, r.t))
        elif kind[0] == "top":
            r.fail(Status.LEFT_CHANNEL, rules.message_left_top(params.channel.height, r.t))
        if r.status is not Status.COMPLETED or _ends_after_event(r, leaps):
            break
    if r.status is Status.COMPLETED and not r.message:
        r.message = rules.message_completed(r.n_leaps, r.t - params.start.t0, leaps)
    r.events.append(Event(r.t, "end", None, None, tuple(r.q), tuple(r.qd), tuple(r.q), tuple(r.qd),
                          mode_after=r.status.value))
    r.mark_painleve()
    r.wall_time = _time.perf_counter() - wall_clock
    return r
