"""The return-map controller: its linearised map is the gait's (the Floquet multipliers of
the limit-cycle analysis), its closed loop is stable, and it brings a kicked gait back
faster than open loop does."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from dynaclimb.analysis.limitcycle import limit_cycle
from dynaclimb.control.returnmap import ReturnMapController
from dynaclimb.errors import ParameterError
from dynaclimb.params import preset

sys.path.insert(0, str(Path(__file__).parents[1] / "examples"))
from kick_recovery import back_after, recovery  # noqa: E402


@pytest.fixture(scope="module")
def controller():
    return ReturnMapController(preset("paper-sim"))


def test_the_linearised_map_has_the_gaits_multipliers(controller):
    lc = limit_cycle(preset("paper-sim"))
    mine = np.sort(np.abs(controller.multipliers))
    theirs = np.sort(np.abs(lc.multipliers))
    np.testing.assert_allclose(mine, theirs, atol=1e-6)
    assert mine[-1] == pytest.approx(0.646, abs=5e-4)


def test_the_closed_loop_is_stable_and_faster(controller):
    rho_open = np.max(np.abs(controller.multipliers))
    rho_closed = np.max(np.abs(controller.closed_loop))
    assert rho_closed < 0.6 * rho_open


@pytest.mark.parametrize("kick", [2.0, 10.0])
def test_a_kicked_gait_comes_back_faster_under_control(controller, kick):
    p = preset("paper-sim")
    devs_open, ok_open = recovery(p, controller, kick, closed_loop=False)
    devs_lqr, ok_lqr = recovery(p, controller, kick, closed_loop=True)
    assert ok_open and ok_lqr
    assert back_after(devs_lqr) <= 6 < back_after(devs_open)
    assert devs_lqr[5] < 0.05 and devs_open[5] > 0.3


def test_bad_weight_is_one_line():
    with pytest.raises(ParameterError) as e:
        ReturnMapController(preset("paper-sim"), r=-1.0)
    assert "\n" not in str(e.value) and "r =" in str(e.value)
