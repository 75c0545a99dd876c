"""plot.scenery: an environment's walls and pegs in every picture; the planes as before."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")

from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402

from dynaclimb.environment.spec import Environment  # noqa: E402
from dynaclimb.params import preset  # noqa: E402
from dynaclimb.plot import scenery  # noqa: E402
from dynaclimb.plot.robot import walls  # noqa: E402

# a channel narrowing upward, a ledge in the left wall, two pegs (one out of the range drawn)
LEFT = ((-0.045, 0.0), (-0.04, 0.05), (-0.04, 0.08), (-0.03, 0.08), (-0.025, 0.2))
RIGHT = ((0.045, 0.0), (0.025, 0.2))
PEGS = ((0.0, 0.1, 0.004), (0.01, 0.15, 0.003), (0.0, 2.0, 0.005))
TAPER = Environment(left_wall=LEFT, right_wall=RIGHT, pegs=PEGS, name="taper")
Y_LO, Y_HI = -0.02, 0.25


@pytest.fixture(scope="module")
def params():
    return dataclasses.replace(preset("paper-sim"), environment=TAPER)


def _axes():
    return Figure().add_subplot()


def _by_gid(ax, gid):
    return [a for a in ax.get_children() if a.get_gid() == gid]


def _on_line(a, b, y):
    (xa, ya), (xb, yb) = a, b
    return xa + (xb - xa) * (y - ya) / (yb - ya)


def test_walls_are_the_polylines_extended_to_the_range(params):
    ax = _axes()
    scenery.draw_scenery(ax, params, Y_LO, Y_HI, width=0.01)
    (lines,) = _by_gid(ax, "walls")
    assert isinstance(lines, LineCollection)
    left, right = lines.get_segments()
    for drawn, wall in ((left, LEFT), (right, RIGHT)):
        # every vertex, in order, between the two ends on the extended first and last segments
        np.testing.assert_array_equal(drawn[1:-1], np.array(wall))
        assert drawn[0, 1] == Y_LO and drawn[-1, 1] == Y_HI
        assert drawn[0, 0] == pytest.approx(_on_line(wall[0], wall[1], Y_LO), abs=1e-15)
        assert drawn[-1, 0] == pytest.approx(_on_line(wall[-2], wall[-1], Y_HI), abs=1e-15)
    assert lines.get_linewidths()[0] >= 1.5
    np.testing.assert_array_equal(lines.get_colors()[0], [0.0, 0.0, 0.0, 1.0])


def test_the_solid_is_beyond_each_wall(params):
    ax = _axes()
    scenery.draw_scenery(ax, params, Y_LO, Y_HI, width=0.01)
    left, right = _by_gid(ax, "wall_solid")
    assert isinstance(left, Polygon) and isinstance(right, Polygon)
    inside = lambda patch, pt: patch.get_path().contains_point(pt)  # noqa: E731 (data coords)
    # under the ledge (y < 0.08) the left wall is at x = -0.04, above it at -0.03 and beyond
    assert inside(left, (-0.042, 0.06)) and not inside(left, (-0.038, 0.06))
    assert inside(left, (-0.035, 0.1)) and not inside(left, (-0.025, 0.1))
    assert inside(right, (0.04, 0.1)) and not inside(right, (0.03, 0.1))
    assert not inside(left, (0.0, 0.1)) and not inside(right, (0.0, 0.1))
    assert matplotlib.colors.to_rgb(left.get_facecolor())[0] > 0.8  # light grey


def test_pegs_are_circles_with_their_centres_and_radii(params):
    ax = _axes()
    scenery.draw_scenery(ax, params, Y_LO, Y_HI, width=0.01)
    pegs = _by_gid(ax, "pegs")
    assert all(isinstance(c, Circle) for c in pegs)
    # the peg at y = 2 m is out of the range drawn
    assert [(*c.center, c.radius) for c in pegs] == [p for p in PEGS if p[1] < 1.0]
    assert all(c.get_fill() for c in pegs)


def test_wall_extent_covers_the_walls_and_pegs_of_the_range(params):
    assert scenery.wall_extent(params, 0.0, 0.2) == (-0.045, 0.045)
    lo, hi = scenery.wall_extent(params, 0.1, 0.2)
    assert lo == pytest.approx(_on_line(LEFT[-2], LEFT[-1], 0.1)) and hi == pytest.approx(0.035)
    # extended walls below the first vertex; a peg reaching past the wall counts
    assert scenery.wall_extent(params, -0.1, -0.05)[0] == pytest.approx(-0.055)
    wide = dataclasses.replace(params, environment=dataclasses.replace(TAPER, pegs=((0.03, 0.15, 0.01),)))
    assert scenery.wall_extent(wide, 0.1, 0.2)[1] == pytest.approx(0.04)
    assert scenery.wall_extent(wide, 0.1, 0.2, pegs=False)[1] == pytest.approx(0.035)
    plain = preset("paper-sim")
    assert scenery.wall_extent(plain, 0.0, 1.0) == (-plain.channel.d / 2, plain.channel.d / 2)


def test_wall_polyline_clips_inside_the_vertices():
    line = scenery.wall_polyline(LEFT, 0.06, 0.1)
    np.testing.assert_allclose(line, [(-0.04, 0.06), (-0.04, 0.08), (-0.03, 0.08),
                                      (_on_line(LEFT[-2], LEFT[-1], 0.1), 0.1)], atol=1e-15)
    # a ledge at the range's edge is kept whole
    np.testing.assert_array_equal(scenery.wall_polyline(LEFT, 0.08, 0.08), [(-0.04, 0.08), (-0.03, 0.08)])


def _signature(ax):
    out = []
    for a in ax.get_children():
        if isinstance(a, LineCollection):
            out.append(("lines", a.get_gid(), [s.tolist() for s in a.get_segments()],
                        a.get_linewidths().tolist(), a.get_colors().tolist(), a.get_label()))
        elif isinstance(a, PolyCollection):
            out.append(("fill", a.get_gid(), [p.vertices.tolist() for p in a.get_paths()],
                        a.get_hatch(), a.get_facecolor().tolist()))
    return out


def test_without_an_environment_it_draws_what_walls_draws():
    p = preset("paper-sim")
    a, b = _axes(), _axes()
    walls(a, p.channel.d, -0.1, 0.3, width=0.02, label="walls")
    scenery.draw_scenery(b, p, -0.1, 0.3, width=0.02, label="walls")
    assert _signature(a) == _signature(b) and len(_signature(a)) == 3
    assert not _by_gid(b, "pegs") and not _by_gid(b, "wall_solid")


def test_environment_line_names_the_walls_and_pegs(params):
    assert scenery.environment_line(params) == (
        "Environment taper: left wall 4 segments, right wall 1 segment, 3 pegs")
    assert "planes" in scenery.environment_line(preset("paper-sim"))


# --- the figures and the animation draw it -----------------------------------------------------

@pytest.fixture(scope="module")
def traj(params):
    from dynaclimb.simulation import simulate

    run = simulate(preset("paper-sim"), leaps=6)
    # the run in the planes, drawn in the taper: the pictures only read the params
    return dataclasses.replace(run, params=params)


def _check_drawn(ax):
    """The two walls are on ``ax``, and what of them is in its height range is inside its x-range."""
    (lines,) = _by_gid(ax, "walls")
    assert isinstance(lines, LineCollection) and len(lines.get_segments()) == 2
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    for seg in lines.get_segments():
        shown = seg[(seg[:, 1] >= y0) & (seg[:, 1] <= y1)]
        assert np.all(shown[:, 0] > x0) and np.all(shown[:, 0] < x1), (shown, x0, x1)


def test_the_climb_plot_draws_the_environment(traj):
    from dynaclimb.plot.climb import plot_climb

    fig = plot_climb(traj)
    (ax,) = [a for a in fig.axes if a.get_label() == "climb"]
    _check_drawn(ax)
    assert "taper" in ax.get_title()
    y0, y1 = ax.get_ylim()
    lo, hi = scenery.wall_extent(traj.params, y0, y1)
    x0, x1 = ax.get_xlim()
    assert x0 < lo and x1 > hi


def test_the_paper_figures_draw_the_environment(traj):
    from dynaclimb.plot import figures

    fig3 = figures.fig3_gaits(traj, traj)
    for ax in fig3.axes:
        if ax.get_label().startswith("fig3"):
            _check_drawn(ax)
    fig9 = figures.fig9_filmstrip(traj, frames=4, cycles=2)
    panels = [ax for ax in fig9.axes if ax.get_label().startswith(("cycle-", "end-"))]
    assert len(panels) == 6
    for ax in panels:
        _check_drawn(ax)
    fig7 = figures.fig7_com(traj)
    (ax,) = [a for a in fig7.axes if a.get_label() == "com"]
    _check_drawn(ax)


def test_the_animation_shows_the_walls_around_the_robot_all_the_way_up(traj):
    from dynaclimb.plot.animate import Animator

    anim = Animator(traj)
    (lines,) = _by_gid(anim.ax, "walls")
    x0, x1 = anim.ax.get_xlim()
    for t in (float(traj.t[0]), float(traj.t[len(traj.t) // 2]), float(traj.t[-1])):
        anim.update(t)
        y0, y1 = anim.ax.get_ylim()
        for seg in lines.get_segments():
            # the walls are drawn over the whole visible window, inside the x-range
            assert seg[0, 1] <= y0 and seg[-1, 1] >= y1
            shown = seg[(seg[:, 1] >= y0) & (seg[:, 1] <= y1)]
            assert np.all(shown[:, 0] > x0) and np.all(shown[:, 0] < x1)
        assert anim.frame(t).shape == (anim.size[1], anim.size[0], 3)
    assert len(_by_gid(anim.ax, "pegs")) >= 1


def test_the_report_names_the_environment(traj):
    from dynaclimb.plot.report import html_report

    page = html_report(traj, dpi=40)
    assert ('<p class="note" id="environment">Environment taper: left wall 4 segments, right '
            'wall 1 segment, 3 pegs.</p>') in page
