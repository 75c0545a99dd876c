"""The modes of the hybrid system in an environment: :class:`ModeSystem` with the contact
pairs of a :class:`~dynaclimb.model.scene.Scene` and gravity in any in-plane direction.

The vector field, the lift-off and stick/slip guards and the contact problems are those of
:mod:`dynaclimb.model.modes`, with each pair's kinematics from the scene.  The gap guards
are the scene's signed distances (:mod:`dynaclimb.model.scene`), one for each feature near
the body, and one more guard, ``rescan``, fires when the hinge has moved far enough that
the list of near features must be made again.

"Up" is against gravity: the fall and top guards measure the CoM's height along
(-sin delta, cos delta), with delta = ``gravity.direction``.
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model import contact as ct
from dynaclimb.model import kinematics as model
from dynaclimb.model import rules
from dynaclimb.model.modes import GAP_MARGIN, TOUCH_GAP, Guard, ModeSystem
from dynaclimb.model.scene import BOB, BOB_WALL, END_LEAD, Scene, in_notch, past_convex_end, scene_of
from dynaclimb.params import ClimberParams

__all__ = ["SceneModes", "height"]


def height(q: np.ndarray, robot, g_dir: float) -> float:
    """The CoM's height against gravity (m): y when gravity is along -y."""
    x, y = model.com(q, robot)
    if g_dir == 0.0:
        return float(y)
    return float(math.cos(g_dir) * y - math.sin(g_dir) * x)


class SceneModes(ModeSystem):
    """A run's robot, drive, contact law and environment."""

    def __init__(self, params: ClimberParams):
        super().__init__(params)
        self.scene: Scene = scene_of(params)
        self.g_dir = float(params.gravity.direction)
        self.q_scan = np.zeros(4)
        self.near: list[tuple] = []
        # many guards of small features near the body: a dip that ends a segment below a
        # guard is located (reference._late_zero) rather than reported as a missed contact
        self.late_zeros = True

    def rescan_at(self, q) -> None:
        """List the features near the pose q (:meth:`Scene.near_features`)."""
        self.q_scan = np.array(q, dtype=float)
        self.near = self.scene.near_features(self.q_scan)

    # -- the contact pairs ---------------------------------------------------------------
    def kin(self, q, qd, key):
        return self.scene.kinematics(q, qd, key)

    def pair_gap(self, q, key) -> float:
        return float(self.scene.pair_gap(q, key))

    def guard_key(self, key) -> tuple:
        return self.scene.guard_of(key)

    def watched_guards(self, contacts) -> set:
        """The guards the closed contacts hold at zero (:meth:`Scene.watching`)."""
        out: set = set()
        for c in contacts:
            out |= self.scene.watching(c.key)
        return out

    def struck_pair(self, q, guard: tuple, qd=None) -> tuple:
        return self.scene.resolve(q, guard, qd)

    def world_force_of(self, q, key, lam) -> np.ndarray:
        return self.scene.world_force(q, key, lam)

    def names(self, key) -> tuple[str, str]:
        return model.BODY_FEATURES[key[0]], model.WALLS[key[1]]

    def mode_forces(self, q, qd, phi_ddot, contacts):
        return ct.mode_dynamics(q, qd, self.robot, self.g, phi_ddot, contacts, self.mu,
                                kinematics=self.scene.kinematics, g_dir=self.g_dir)

    def _touching(self, q, within: float) -> dict:
        """Guard key -> value of every near guard with |value| <= within."""
        out = {}
        for gk in self.near:
            v = self.scene.guard_value(q[0], q[1], q[2], gk, q[3])
            if abs(v) <= within:
                out[gk] = float(v)
        return out

    def touching_pairs(self, q, within: float, resolve: bool = False) -> dict:
        found = self._touching(q, within)
        if not resolve:
            return found
        return {self.scene.resolve(q, gk): v for gk, v in found.items()}

    def joining(self, q, contacts, struck) -> list[tuple]:
        """Who joins an impact: the closed pairs, the struck pair, then every other pair
        within TOUCH_GAP (rules.joining_pairs' order: by guard)."""
        out = [cp.key for cp in contacts]
        if struck not in out:
            out.append(struck)
        watched = set().union(*(self.scene.watching(k) for k in out))
        for gk in sorted(self._touching(q, TOUCH_GAP)):
            if gk in watched:
                continue
            pair = self.scene.resolve(q, gk)
            if pair not in out:
                out.append(pair)
        return out

    def missed_message(self, q, closed, t: float) -> str | None:
        for gk in self.near:
            if gk in closed:
                continue
            v = self.scene.guard_value(q[0], q[1], q[2], gk, q[3])
            if v < -self.tol.penetration:
                body, wall = self.names(self.scene.resolve(q, gk))
                return rules.message_missed_contact(body, _where(gk, wall), -v, t)
        return None

    def start_refusal(self, q) -> str | None:
        self.rescan_at(q)
        worst, where = 0.0, None
        for gk in self.near:
            v = self.scene.guard_value(q[0], q[1], q[2], gk, q[3])
            if v < -self.tol.penetration and v < worst:
                worst, where = v, gk
        if where is None:
            return None
        body, wall = self.names(self.scene.resolve(q, where))
        return rules.message_bad_start_env(body, _where(where, wall), -worst, self.scene.env.name)

    def com_height(self, q) -> float:
        return height(q, self.robot, self.g_dir)

    def potential(self, q) -> float:
        return model.potential_energy(q, self.robot, self.g, self.g_dir)

    # -- the vector field ----------------------------------------------------------------
    def dynamics(self, t: float, s: np.ndarray, contacts):
        q, qd, phi_ddot = self.full_state(t, s)
        qdd, tau, lam = ct.mode_dynamics(q, qd, self.robot, self.g, phi_ddot, contacts, self.mu,
                                         kinematics=self.scene.kinematics, g_dir=self.g_dir)
        return q, qd, qdd, tau, lam

    def tangential_velocity(self, q, qd, cp: ct.ContactPoint) -> float:
        """A contact's sliding speed along its tangent (m/s)."""
        return float(self.scene.kinematics(q, qd, cp.key)[1][1])

    # -- the guards ------------------------------------------------------------------------
    def guards(self, contacts, dyn, release_gaps: dict, muted: set, y_com0: float) -> list[Guard]:
        """Every guard of the mode: gaps of the features near the last rescan's pose,
        contact changes, fall and top, and the rescan."""
        scene, q_scan = self.scene, self.q_scan
        watched = self.watched_guards(contacts)
        out: list[Guard] = []
        for gk in self.near:
            if gk in watched:
                continue
            offset = 0.0
            if gk in release_gaps:
                offset = max(0.0, -release_gaps[gk]) + GAP_MARGIN
            if gk[0] >= BOB_WALL:
                out.append(self._pendulum_gap_guard(gk, offset))
                continue

            def g_gap(t, s, gk=gk, offset=offset):
                return scene.guard_value(s[0], s[1], s[2], gk) + offset

            def g_gap_vec(t, S, gk=gk, offset=offset):
                return scene.guard_values(S[0], S[1], S[2], gk) + offset

            out.append(Guard(("gap",) + gk, g_gap, g_gap_vec))
        out += self._contact_guards(contacts, dyn, muted)
        out += self._end_guards(y_com0, q_scan)
        return out

    def _pendulum_gap_guard(self, gk: tuple, offset: float) -> Guard:
        """The gap guard of a pendulum feature: phi is the drive's at time t."""
        scene, drive = self.scene, self.drive

        def g_gap(t, s):
            return scene.guard_value(s[0], s[1], s[2], gk, drive.phi(t)[0]) + offset

        def g_gap_vec(t, S):
            phi = drive.angle(t)
            return scene.guard_values(S[0], S[1], S[2], gk, phi) + offset

        return Guard(("gap",) + gk, g_gap, g_gap_vec)

    def _slides(self, cp) -> bool:
        return not self.scene.no_slip(cp.key)  # a point on a vertex cannot slide

    def _feature_guards(self, i: int, cp: ct.ContactPoint, contacts) -> list[Guard]:
        """A sliding corner reaching its segment's end (unless it sits in a notch,
        :func:`scene.in_notch`); an edge's touching point reaching a corner; an edge turning
        flush onto the peg a corner sits on (``feature_change`` guards, each naming how the
        pair changes)."""
        scene = self.scene
        if cp.feature[0] == 0 and in_notch(cp.key, [c.key for c in contacts]):
            return []
        if cp.corner >= BOB:
            return self._pendulum_feature_guards(i, cp)
        if cp.corner < 4 and cp.feature[0] == 0 and cp.state != ct.STICK:
            def g_seg(t, s, key=cp.key):
                q = np.array([s[0], s[1], s[2], 0.0])
                return scene.segment_margin(q, key) - END_LEAD

            return [Guard(("feature_change", i, "segment_end"), g_seg)]
        if cp.corner >= 4:
            def g_end(t, s, key=cp.key):
                q = np.array([s[0], s[1], s[2], 0.0])
                return scene.edge_margin(q, key)

            return [Guard(("feature_change", i, "edge_end"), g_end)]
        if cp.feature[0] != 2:
            return []
        out = []
        for edge in scene.corner_edges(cp.corner):
            def g_flush(t, s, key=cp.key, edge=edge):
                q = np.array([s[0], s[1], s[2], 0.0])
                return scene.corner_margin(q, key, edge)

            out.append(Guard(("feature_change", i, edge), g_flush))
        return out

    def _pendulum_feature_guards(self, i: int, cp: ct.ContactPoint) -> list[Guard]:
        """A sliding bob reaching its segment's end; a feature's foot on the rod reaching
        the rod's end (``feature_change`` guards, as the body's)."""
        scene, drive = self.scene, self.drive
        if cp.corner == BOB:
            if cp.feature[0] != 0 or cp.state == ct.STICK:
                return []

            def g_seg(t, s, key=cp.key):
                return scene.segment_margin(np.array([s[0], s[1], s[2], drive.phi(t)[0]]), key) - END_LEAD

            return [Guard(("feature_change", i, "segment_end"), g_seg)]

        def g_rod(t, s, key=cp.key):
            return scene.rod_margin(np.array([s[0], s[1], s[2], drive.phi(t)[0]]), key)

        return [Guard(("feature_change", i, "rod_end"), g_rod)]

    def changed_pair(self, q, cp: ct.ContactPoint, how) -> tuple[tuple, bool]:
        """(the pair a ``feature_change`` guard leads to, whether it is struck): the edge's
        end corner, the edge turned flush, or the vertex or next segment past a segment's
        end.  An edge sliding over a wall vertex off its end leaves the vertex (None): the
        vertex passes the corner, and a point cannot slide on a point; so may a sliding
        corner past a segment's convex end (:func:`scene.past_convex_end`).  If the motion
        then brings the body back onto the vertex or a wall, that is a new impact."""
        key = cp.key
        if how == "rod_end":
            return self.scene.rod_end_pair(q, key), False
        if how == "edge_end":
            new = self.scene.edge_end_pair(q, key)
            if new[2] == 1 and cp.state != ct.STICK:
                return None, False
            return new, False
        if how == "segment_end":
            new, struck = self.scene.segment_end_pair(q, key)
            return past_convex_end(new, key[3], q[2], self.scene.walls[key[1]].Tl[key[3]]), struck
        return (4 + how,) + key[1:], False

    def _end_guards(self, y_com0: float, q_scan: np.ndarray) -> list[Guard]:
        g_dir = self.g_dir

        def g_fall(t, s):
            q = np.array([s[0], s[1], s[2], self.drive.phi(t)[0]])
            return height(q, self.robot, g_dir) - (y_com0 - self.tol.fall_distance)

        out = [Guard(("fall",), g_fall)]
        top = self.p.channel.height
        if math.isfinite(top):
            def g_top(t, s):
                q = np.array([s[0], s[1], s[2], self.drive.phi(t)[0]])
                return top - height(q, self.robot, g_dir)

            out.append(Guard(("top",), g_top))
        if not self.scene.has_local_features:
            return out  # walls alone: every wall guard is always listed
        x0, y0, reach = q_scan[0], q_scan[1], self.scene.rescan

        def g_rescan(t, s):
            return reach - math.hypot(s[0] - x0, s[1] - y0)

        out.append(Guard(("rescan",), g_rescan))
        return out

    # -- the contact problems ----------------------------------------------------------------
    def solve_force(self, q, qd, phi_ddot, pairs, previous, forbid=None):
        sol = ct.solve_contacts(q, qd, self.robot, self.g, phi_ddot, pairs, mu=self.mu,
                                level="force", previous=previous, forbid=forbid,
                                force_scale=self.force_scale, accel_scale=self.accel_scale,
                                kinematics=self.scene.kinematics, g_dir=self.g_dir,
                                no_slip=self._no_slip(pairs))
        self._note(sol)
        return sol

    def solve_impulse(self, q, qd, pairs, previous, e: float | None = None):
        e = self.e if e is None else e
        sol = ct.solve_contacts(q, qd, self.robot, self.g, 0.0, pairs, mu=self.mu, e=e,
                                level="impulse", previous=previous,
                                force_scale=self.impulse_scale, accel_scale=self.velocity_scale,
                                kinematics=self.scene.kinematics, g_dir=self.g_dir,
                                no_slip=self._no_slip(pairs))
        self._note(sol)
        return sol

    def _no_slip(self, pairs) -> frozenset:
        """The pairs that stick or separate only: a point (a corner, a point bob) on a wall
        vertex (:meth:`Scene.no_slip`)."""
        return frozenset(k for k in pairs if self.scene.no_slip(k))

    def project(self, q, qd, contacts):  # noqa: D102
        """The impulse that puts q_dot on a mode's velocity constraints."""
        return ct.project_velocities(q, qd, self.robot, contacts, self.mu,
                                     kinematics=self.scene.kinematics)

    def forces_world(self, contacts, lam, q=None) -> np.ndarray:
        """(4, 2) world-frame force of the environment, booked at each pair's corner
        (:meth:`Scene.booked_corner`)."""
        F = np.zeros((4, 2))
        for c, l in zip(contacts, lam):
            corner = Scene.booked_corner(c.key, q, self.scene)
            if corner is not None:  # the pendulum's force is no corner's
                F[corner] += self.scene.world_force(q, c.key, l)
        return F


def _where(guard: tuple, wall: str) -> str:
    """The environment feature a guard watches, for messages: "the left wall", "peg 3"."""
    from dynaclimb.model.scene import BOB_PEG, ROD_PEG
    from dynaclimb.model.scene import PEG as PEG_GUARD

    return f"peg {guard[1]}" if guard[0] in (PEG_GUARD, BOB_PEG, ROD_PEG) else f"the {wall} wall"
