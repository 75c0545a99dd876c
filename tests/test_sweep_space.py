"""Design spaces: parsing, grid order, sampling within bounds and from a seed."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynaclimb.params import ParameterError
from dynaclimb import sweep


def test_grid_is_the_product_last_name_fastest():
    space = sweep.grid([sweep.parse_axis("A=0.3:0.5:3"), sweep.parse_axis("omega=60,70")])
    assert space.shape == (3, 2) and space.size == 6
    np.testing.assert_allclose(space.table[:3], [[0.3, 60], [0.3, 70], [0.4, 60]])
    assert space.overrides(1) == ["A=0.3", "omega=70.0"]
    assert space.units == ("rad", "rad/s")


@pytest.mark.parametrize("spec, words", [
    ("A", "malformed"), ("A=1:2", "malformed"), ("A=1:2:0", "COUNT >= 1"),
    ("nope=1,2", "unknown parameter 'nope'"), ("A=", "no values"), ("A=1,x", "malformed")])
def test_bad_axes_are_one_line_errors(spec, words):
    with pytest.raises(ParameterError, match=words) as info:
        sweep.parse_axis(spec)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("spec, words", [
    ("A=1", "NAME=LO:HI"), ("A=2:1", "LO < HI"), ("zz=0:1", "unknown parameter")])
def test_bad_bounds_are_one_line_errors(spec, words):
    with pytest.raises(ParameterError, match=words):
        sweep.parse_bounds(spec)


def test_a_name_twice_is_refused():
    with pytest.raises(ParameterError, match="twice"):
        sweep.grid([("A", [1.0]), ("A", [2.0])])
    with pytest.raises(ParameterError, match="twice"):
        sweep.samples([("A", 0.0, 1.0), ("A", 0.0, 1.0)], 4)


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 60), seed=st.integers(0, 2**31), method=st.sampled_from(["lhs", "random"]))
def test_samples_lie_in_their_box_and_repeat_from_the_seed(n, seed, method):
    bounds = [("A", 0.3, 0.7), ("omega", 50.0, 90.0)]
    a = sweep.samples(bounds, n, method, seed)
    b = sweep.samples(bounds, n, method, seed)
    assert a.table.shape == (n, 2) and np.array_equal(a.table, b.table)
    assert (a.table[:, 0] >= 0.3).all() and (a.table[:, 0] <= 0.7).all()
    assert (a.table[:, 1] >= 50).all() and (a.table[:, 1] <= 90).all()
    if method == "lhs":  # one sample in each of the n strata of every coordinate
        strata = np.floor((a.table[:, 0] - 0.3) / 0.4 * n).astype(int)
        assert sorted(np.minimum(strata, n - 1)) == list(range(n))


def test_unknown_method_is_refused():
    with pytest.raises(ParameterError, match="lhs, random"):
        sweep.samples([("A", 0.0, 1.0)], 4, "sobol")
