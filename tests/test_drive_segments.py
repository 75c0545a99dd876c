"""Laws of the segmented drive (dynaclimb.model.drive): C2 at every join, the blend gone
after its window, the speed bounds true bounds, and the paper's sine left exactly alone."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from dynaclimb.errors import ParameterError
from dynaclimb.model.drive import DriveSegment, from_drive, join
from dynaclimb.params import preset

_amp = st.floats(0.0, 1.2)
_omega = st.floats(20.0, 150.0)
_offset = st.floats(-0.5, 0.5)


def _chain(t_joins, settings_):
    seg = from_drive(preset("paper-sim").drive)
    segs = [seg]
    for t, (A, w, c) in zip(t_joins, settings_):
        seg = join(seg, t, A=A, omega=w, offset=c)
        segs.append(seg)
    return segs


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(_amp, _omega, _offset), min_size=1, max_size=4),
       st.lists(st.floats(0.005, 0.05), min_size=4, max_size=4))
def test_phi_is_c2_across_every_join(choices, gaps):
    t_joins = list(np.cumsum(gaps[:len(choices)]) + 0.01)
    segs = _chain(t_joins, choices)
    for a, b, t in zip(segs[:-1], segs[1:], t_joins):
        pa, pb = np.array(a.phi(t)), np.array(b.phi(t))
        scale = np.array([1.0, b.omega, b.omega ** 2])
        np.testing.assert_allclose(pb / scale, pa / scale, rtol=0, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(_amp, _omega, _offset, st.floats(0.0, 0.2))
def test_the_blend_ends_with_its_window_and_its_derivatives_are_the_values_rates(A, w, c, t):
    seg = join(from_drive(preset("paper-sim").drive), t, A=A, omega=w, offset=c)
    after = t + seg.blend * (1 + 1e-9) + 1e-12
    plain = DriveSegment(A=seg.A, omega=seg.omega, phase=seg.phase, offset=seg.offset)
    assert seg.phi(after + 0.01) == plain.phi(after + 0.01)
    # phi_dot and phi_ddot are the derivatives of phi (central differences inside the window)
    for tau in np.linspace(0.1, 0.9, 5) * seg.blend:
        h = 1e-6 * seg.blend
        p0, p1 = seg.phi(t + tau - h), seg.phi(t + tau + h)
        p = seg.phi(t + tau)
        assert (p1[0] - p0[0]) / (2 * h) == pytest.approx(p[1], rel=1e-5, abs=1e-6 * w)
        assert (p1[1] - p0[1]) / (2 * h) == pytest.approx(p[2], rel=1e-5, abs=1e-6 * w * w)


@settings(max_examples=40, deadline=None)
@given(_amp, _omega, _offset, st.floats(0.0, 0.2))
def test_speed_bounds_bound(A, w, c, t):
    seg = join(from_drive(preset("paper-sim").drive), t, A=A, omega=w, offset=c)
    ts = t + np.linspace(0.0, 1.0, 1001) * seg.blend
    vals = np.array([seg.phi(x) for x in ts])
    b1, b2, b3 = seg.speed_bounds()
    assert np.max(np.abs(vals[:, 1])) <= b1 and np.max(np.abs(vals[:, 2])) <= b2
    jerk = np.abs(np.diff(vals[:, 2]) / np.diff(ts)) if seg.blend else np.zeros(1)
    assert np.max(jerk) <= b3 * (1 + 1e-3)


def test_the_same_setting_is_no_join_and_the_paper_sine_stays_exact():
    d = preset("paper-sim").drive
    seg = from_drive(d)
    assert join(seg, 0.123, A=d.A, omega=d.omega, offset=0.0) is seg
    for t in np.linspace(0, 1, 7):
        assert seg.phi(t) == d.phi(t)
    ts = np.linspace(0, 1, 7)
    np.testing.assert_array_equal(seg.angle(ts), d.angle(ts))


@pytest.mark.parametrize("kw, field", [(dict(A=-0.1, omega=70.0), "A"), (dict(A=0.5, omega=0.0), "omega"),
                                       (dict(A=2.0, omega=70.0, offset=1.5), "offset"),
                                       (dict(A=0.5, omega=math.nan), "omega"),
                                       (dict(A=0.5, omega=70.0, blend=-1.0), "blend")])
def test_bad_settings_are_one_line(kw, field):
    with pytest.raises(ParameterError) as e:
        join(from_drive(preset("paper-sim").drive), 0.1, **kw)
    msg = str(e.value)
    assert "\n" not in msg and field in msg and "allowed" in msg
