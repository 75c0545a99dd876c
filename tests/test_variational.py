"""DP of the leap-to-leap return map from variational equations and saltation matrices.

:func:`dynaclimb.analysis.variational.jacobian_saltation` linearises the hybrid flow phase by phase;
:func:`dynaclimb.analysis.limitcycle.jacobian_fd` differences whole simulations.  The two share
only the event sequence, so their agreement checks both (and the saltation algebra).

1. at paper-sim's limit cycle the two DPs and their Floquet multipliers agree to 1e-4;
2. the same at a section point off the cycle: it is the Jacobian of the map, not only at
   the fixed point;
3. the events matter: the product of the flows without the saltation matrices (or with
   any one of them dropped) is far from DP;
4. the zero multiplier is structural: the stance vector field at z is DP's kernel;
5. the method follows a longer mode sequence (paper-experiment: two stances and two
   flights per leap, and an impact on the wall just left) as well.
"""

from __future__ import annotations

import functools

import numpy as np

from dynaclimb.analysis import limitcycle
from dynaclimb.analysis import variational
from dynaclimb.params import preset

TOL = 1e-4


@functools.cache
def _paper_sim():
    p = preset("paper-sim")
    lc = limitcycle.limit_cycle(p)
    fp = lc.fixed_point
    assert fp.converged
    leap = variational.leap_variational(p, fp.z, fp.corner)
    return p, lc, leap


def _rel(A, B):
    return float(np.max(np.abs(A - B)) / np.linalg.norm(B))


def _sorted_eigs(J):
    ev = np.linalg.eigvals(J)
    return ev[np.lexsort((ev.imag, np.round(np.abs(ev), 8)))]


def test_fixed_point_saltation_matches_finite_differences():
    p, lc, leap = _paper_sim()
    fp = lc.fixed_point
    # the mode sequence the brief requires: stance -> lift-off -> flight -> impact
    assert [s.label for s in leap.segments] == ["stance[top-right@right:stick]", "flight"]
    assert [j.kind for j in leap.jumps] == ["liftoff", "impact"]
    # the variational run re-locates the simulator's events and reaches the same landing
    assert leap.event_time_error < 1e-10
    np.testing.assert_allclose(leap.z_end, fp.z, atol=1e-8)
    assert leap.corner_end == fp.corner

    J = variational.jacobian_saltation(p, fp.z, fp.corner)
    np.testing.assert_allclose(J, leap.jacobian, rtol=0, atol=1e-12)
    norm = np.linalg.norm(lc.jacobian)
    np.testing.assert_allclose(J, lc.jacobian, rtol=0, atol=TOL * norm)
    np.testing.assert_allclose(_sorted_eigs(J), _sorted_eigs(lc.jacobian), rtol=0, atol=TOL)
    # the paper-sim cycle: a stable complex pair and a zero multiplier
    mult = limitcycle.floquet(J)
    np.testing.assert_allclose(abs(mult[0]), 0.6462, atol=1e-3)
    assert abs(mult[2]) < 1e-6


def test_off_cycle_point_saltation_matches_finite_differences():
    p, lc, _ = _paper_sim()
    fp = lc.fixed_point
    z = fp.z + np.array([0.03, 0.4, 0.08])
    land, _ = limitcycle.return_map(p, z, fp.corner)
    assert np.max(np.abs((land.z - z) / [1.0, p.drive.omega, 1.0])) > 1e-2  # not a fixed point
    leap = variational.leap_variational(p, z, fp.corner)
    np.testing.assert_allclose(leap.z_end, land.z, atol=1e-8)
    J_fd = limitcycle.jacobian_fd(p, z, fp.corner)
    np.testing.assert_allclose(leap.jacobian, J_fd, rtol=0, atol=TOL * np.linalg.norm(J_fd))
    np.testing.assert_allclose(_sorted_eigs(leap.jacobian), _sorted_eigs(J_fd), rtol=0, atol=TOL)
    # and it differs from the Jacobian at the fixed point, so (2) is a separate check
    assert _rel(leap.jacobian, lc.jacobian) > 100 * TOL


def test_saltation_matrices_are_needed():
    _, lc, leap = _paper_sim()
    # the product of the flows alone, the events dropped
    assert _rel(leap.product(saltation=False), lc.jacobian) > 0.5
    # each jump on its own matters
    for k in range(len(leap.jumps)):
        assert _rel(leap.product(drop=(k,)), lc.jacobian) > 0.5, k
    # at the landing S alone is not enough either: z is read at the perturbed landing
    # time, which adds f+ dt_e (to_section = S - f+ dg^T / dg.f-)
    M = leap.dX0_dz
    for seg, jump in zip(leap.segments, leap.jumps):
        M = jump.S @ seg.Phi @ M
    assert _rel(leap.D_out @ M, lc.jacobian) > 0.5
    last = leap.jumps[-1]
    np.testing.assert_allclose(
        last.to_section,
        last.S - np.outer(last.f_plus, last.dg) / (last.dg @ last.f_minus), atol=1e-9)


def test_saltation_matrix_structure():
    _, _, leap = _paper_sim()
    for jump in leap.jumps:
        # the flow maps to the flow: S f- = f+
        np.testing.assert_allclose(jump.S @ jump.f_minus, jump.f_plus,
                                   atol=1e-8 * np.linalg.norm(jump.f_plus))
        # the time is continuous: its row of S is e_t
        np.testing.assert_allclose(jump.S[6], np.eye(7)[6], atol=1e-12)
    # lift-off into flight: the reset is the identity
    np.testing.assert_allclose(leap.jumps[0].DR, np.eye(7), atol=1e-12)


def test_zero_multiplier_is_the_stance_flow_direction():
    p, lc, leap = _paper_sim()
    fp = lc.fixed_point
    v = variational.stance_direction(p, fp.z, fp.corner)
    for J in (leap.jacobian, lc.jacobian):
        assert np.linalg.norm(J @ v) < 1e-6 * np.linalg.norm(J) * np.linalg.norm(v)


def test_start_jacobian_is_the_derivative_of_section_start():
    p, lc, _ = _paper_sim()
    z, corner = lc.fixed_point.z, lc.fixed_point.corner

    def X0(zz):
        st = limitcycle.section_start(p, zz, corner).start
        return np.array([st.x, st.y, st.theta, st.x_dot, st.y_dot, st.theta_dot, st.t0])

    h = 1e-5 * np.array([1.0, p.drive.omega, 1.0])
    fd = np.stack([(X0(z + h[j] * np.eye(3)[j]) - X0(z - h[j] * np.eye(3)[j])) / (2 * h[j])
                   for j in range(3)], axis=1)
    np.testing.assert_allclose(variational.start_jacobian(p, z, corner), fd, rtol=1e-6,
                               atol=1e-9)


def test_longer_mode_sequences_paper_experiment():
    """paper-experiment's gait has leaps with several stance/flight segments, and leaps
    with an impact on the wall just left that does not stick (impact into flight)."""
    from dynaclimb import simulation

    p = preset("paper-experiment")
    traj = simulation.simulate(p, leaps=20, record=False)
    landings = [e for e in traj.events if e.kind == "impact" and ":stick]" in e.mode_after]
    wanted = {
        "two stances": lambda lp: len(lp.segments) >= 4,
        "impact into flight": lambda lp: any(j.kind == "impact" and j.label_after == "flight"
                                             for j in lp.jumps),
    }
    found = {}
    for ev in reversed(landings):
        land = limitcycle.landing_from_trajectory(p, ev)
        leap = variational.leap_variational(p, land.z, land.corner)
        if leap.corner_end != land.corner:
            continue  # jacobian_fd needs the same landing corner
        for name, has in wanted.items():
            if name not in found and has(leap):
                found[name] = (land, leap)
        if len(found) == len(wanted):
            break
    assert set(found) == set(wanted), f"found only {sorted(found)}"
    for name, (land, leap) in found.items():
        J_fd = limitcycle.jacobian_fd(p, land.z, land.corner)
        np.testing.assert_allclose(leap.jacobian, J_fd, rtol=0,
                                   atol=TOL * np.linalg.norm(J_fd), err_msg=name)
        assert _rel(leap.product(saltation=False), J_fd) > 0.1, name
