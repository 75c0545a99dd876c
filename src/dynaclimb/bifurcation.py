"""Bifurcations of the climbing gait as one parameter varies: brute force and continuation.

Two independent views of the same question, "what does the steady gait do as parameter
``name`` goes through ``values``?":

* :func:`brute_force` simulates every value from the default start (released from rest),
  throws away a transient and records the steady Poincaré values: the mirror-normalised
  body angle at each leap's landing impact, the height gained per leap, the landing
  corner, and the gait label of :func:`dynaclimb.metrics.summarize`.  A period-n gait
  shows n distinct landing angles, an irregular (chaotic or quasi-periodic) one a cloud.
  Only attractors are seen.  Failed runs (falling, jamming, an exception) are recorded
  with their status; nothing raises.
* :func:`continue_period1` follows the symmetric period-1 fixed point of the leap-to-leap
  return map P (:func:`dynaclimb.limitcycle.return_map`) by
  natural-parameter continuation (the last fixed point, or a secant extrapolation of
  the last two, as the next Newton guess),
  computes its Floquet multipliers at every step and watches three test functions
  between consecutive steps:

  =================  ==========================================  ======================
  bifurcation        test function (sign change)                 multiplier
  =================  ==========================================  ======================
  period doubling    det(DP^n + I) = prod (lambda_i + 1)          real, through -1
  fold               det(DP^n - I) = prod (lambda_i - 1)          real, through +1
  Neimark-Sacker     max |lambda| - 1 of a complex pair           complex pair, |.| = 1
  =================  ==========================================  ======================

  (complex pairs contribute |lambda + 1|^2 > 0 to the determinants, so only real
  multipliers change their signs).  A sign change is located by a safeguarded
  bracketing search (Illinois false position, falling back to bisection) on the
  parameter to ``locate_rtol`` relative.  At a period doubling the continuation
  switches to the period-2 branch (Newton on P^2 from the attractor near the fixed
  point, or from the fixed point plus a step along the eigenvector of the multiplier
  -1) and follows it both ways, so that a cascade 1 -> 2 -> 4 -> ... is followed as far
  as it goes (``max_period``) and a subcritical doubling shows its fold.  A branch
  that ends is reported as a ``fold`` when its last real multiplier is near +1 and as
  a ``branch-end`` otherwise (a non-smooth end that no multiplier announces).

The gait's map is piecewise smooth: where the orbit's contact sequence changes (a
secondary contact whose stance shrinks to nothing, a landing that stops sticking, a
flat landing) the Jacobian jumps.  The continuation differences with
``limitcycle.jacobian_fd(check_border=True)``, which refuses to difference across such
a border (:class:`~dynaclimb.limitcycle.BorderError`), and a located point whose two
sides differ in contact sequence, or whose critical multiplier jumps, is flagged
``smooth=False`` (a border-collision bifurcation).  The return map ends a leap at the
first *sticking* impact on the other wall, so orbits with bouncing landings stay inside
the 3-D section.  docs/period-doubling.md reports what this finds.

The multipliers are those of P^n, one per n leaps, as in :class:`limitcycle.LimitCycle`.

Results are plain dataclasses of numpy arrays; ``to_xarray()`` converts them to xarray
(imported lazily, so the module loads fast).  :func:`dynaclimb.plot_bifurcation.plot_bifurcation`
draws them; this module never imports matplotlib.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, fields
from typing import Any, Callable, Sequence

import numpy as np

from . import limitcycle as lc
from . import metrics, model
from .hybrid import simulate
from .params import ClimberParams, ParameterError, field_names, with_overrides

__all__ = ["ParameterPath", "interpolate", "apply", "parameter_unit",
           "BruteForceResult", "brute_force", "landings", "BorderError",
           "Branch", "Bifurcation", "ContinuationResult", "continue_period1", "continue_branch",
           "locate", "orbit_events", "feigenbaum_ratios", "leading_multiplier"]


# -- the varied parameter ---------------------------------------------------------------

@dataclass(frozen=True)
class ParameterPath:
    """A one-parameter family that is not a single field: the straight line s in [0, 1]
    from ``start`` to ``end`` through every numeric robot/channel/gravity/drive field.

    ``name`` labels it in results and plots; build one with :func:`interpolate`.
    """

    name: str
    start: ClimberParams
    end: ClimberParams
    unit: str = ""

    def __call__(self, params: ClimberParams, s: float) -> ClimberParams:
        data: dict[str, dict[str, float]] = {}
        for section in ("robot", "channel", "gravity", "drive"):
            a, b = getattr(self.start, section), getattr(self.end, section)
            vals = {}
            for f in fields(a):
                va, vb = getattr(a, f.name), getattr(b, f.name)
                if va != vb:
                    vals[f.name] = float(va + s * (vb - va))
            if vals:
                data[section] = vals
        return ClimberParams.from_dict(data, base=params)


def interpolate(start: ClimberParams, end: ClimberParams, name: str | None = None
                ) -> ParameterPath:
    """The straight line from ``start`` (s = 0) to ``end`` (s = 1); other settings
    (contact, start, tolerances) come from the ``params`` the path is applied to."""
    return ParameterPath(name or f"s ({start.name} -> {end.name})", start, end)


def apply(params: ClimberParams, name: str | ParameterPath, value: float) -> ClimberParams:
    """``params`` with parameter ``name`` (a flat field name such as ``"l_p"``, or a
    :class:`ParameterPath`) set to ``value``."""
    if isinstance(name, ParameterPath):
        return name(params, float(value))
    return with_overrides(params, [f"{name}={float(value)!r}"])


def _label(name: str | ParameterPath) -> str:
    return name.name if isinstance(name, ParameterPath) else str(name)


def parameter_unit(name: str | ParameterPath) -> str:
    """The SI unit of a flat parameter name ('' for a path or a dimensionless one)."""
    if isinstance(name, ParameterPath):
        return name.unit
    from .params import describe_fields

    for _, key, unit, _, _ in describe_fields():
        if key == name:
            return unit
    raise ParameterError(f"unknown parameter {name!r}; allowed: {', '.join(field_names())}")


def _check_section(params: ClimberParams) -> None:
    if params.contact.e != 0 or math.isfinite(params.contact.mu):
        raise ParameterError("continuation: the 3-D landing section needs contact.e = 0 and "
                             "contact.mu = inf (a landing corner that sticks)")


# -- brute force ------------------------------------------------------------------------

@dataclass
class BruteForceResult:
    """Steady Poincaré values of simulations, one row per parameter value.

    A *landing* is, as in :func:`dynaclimb.limitcycle.return_map`, the first impact on the other wall after
    which a corner sticks; a bounce (an impact that leaves at once) does not end a leap.
    Attributes (``n`` values, ``k = record_leaps`` recorded landings; NaN / -1 where a
    run failed or had fewer landings):

    name, unit : str
        The varied parameter and its unit.
    values : (n,)
        Parameter values.
    theta : (n, k)
        Body angle right after each recorded landing, mirror-normalised to the right
        wall (rad): theta > 0 leans the body's top toward the wall it lands on.
    z : (n, k, 3)
        The landings' section points (theta, theta_dot, varphi), as in limitcycle.
    corner : (n, k) int
        Landing corner as a right-wall corner index into ``model.CORNERS`` (-1: none).
    dy : (n, k)
        CoM height gained from the previous landing (m).
    leap_time : (n, k)
        Time from the previous landing (s).
    period : (n,) int
        Period (in leaps) found by ``metrics.summarize``: 0 none (irregular), -1 failed.
    dy_leap : (n,)
        Mean dy over the steady periods (summarize), NaN if no period was found.
    gait, status, message : (n,) str
        Gait label, simulator status and message (or the exception) of each run.
    ok : (n,) bool
        The run completed with at least transient + k landings.
    start : str
        ``"rest"`` (every run from the default start) or ``"follow"`` (each run from the
        previous value's last landing).
    """

    name: str
    unit: str
    values: np.ndarray
    theta: np.ndarray
    z: np.ndarray
    corner: np.ndarray
    dy: np.ndarray
    leap_time: np.ndarray
    period: np.ndarray
    dy_leap: np.ndarray
    gait: np.ndarray
    status: np.ndarray
    message: np.ndarray
    ok: np.ndarray
    start: str = "rest"

    def distinct_theta(self, i: int, tol: float = 1e-5) -> np.ndarray:
        """Sorted distinct landing angles of row ``i`` (within ``tol`` rad)."""
        th = np.sort(self.theta[i][np.isfinite(self.theta[i])])
        if th.size == 0:
            return th
        keep = np.concatenate([[True], np.diff(th) > tol])
        return th[keep]

    def to_xarray(self):
        """An ``xarray.Dataset`` with dims (value, leap); needs xarray installed."""
        xr = _xarray()
        two, one = ("value", "leap"), ("value",)
        return xr.Dataset(
            {"theta": (two, self.theta, {"units": "rad"}),
             "z": (("value", "leap", "coord"), self.z),
             "corner": (two, self.corner),
             "dy": (two, self.dy, {"units": "m"}),
             "leap_time": (two, self.leap_time, {"units": "s"}),
             "period": (one, self.period), "dy_leap": (one, self.dy_leap, {"units": "m"}),
             "gait": (one, self.gait.astype(str)), "status": (one, self.status.astype(str)),
             "ok": (one, self.ok)},
            coords={self.name: ("value", self.values), "leap": np.arange(self.theta.shape[1]),
                    "coord": ["theta", "theta_dot", "varphi"]},
            attrs={"parameter": self.name, "units": self.unit, "start": self.start})


def _xarray():
    try:
        import xarray as xr
    except ImportError as exc:  # a broken install
        raise ImportError("to_xarray() needs xarray (a dependency of dynaclimb): "
                          "pip install -e .") from exc
    return xr


_sticking = lc.is_sticking_landing
BorderError = lc.BorderError


def _landing_of(params: ClimberParams, e) -> lc.Landing:
    """The mirror-normalised section point of any impact event (sticking or not)."""
    if _sticking(e):
        return lc.landing_from_trajectory(params, e)
    c = model.CORNERS.index(e.corner)
    varphi = params.drive.omega * e.t + params.drive.phase
    y_com = float(model.com(np.asarray(e.q_after), params.robot)[1])
    if e.wall == "right":
        return lc.Landing(np.array([e.q_after[2], e.qd_after[2], varphi]), c, y_com, e.t)
    return lc.Landing(np.array([-e.q_after[2], -e.qd_after[2], varphi - math.pi]), c ^ 1,
                      y_com, e.t)


def landings(params: ClimberParams, traj) -> list[lc.Landing]:
    """The trajectory's leap landings, mirror-normalised (``limitcycle.Landing``).

    A leap to the other wall lands at its first impact there after which a corner
    sticks (as in :func:`dynaclimb.limitcycle.return_map`); a leap with no sticking impact there (a finite
    mu that lets the corner slide, or bounces only) lands at its first impact there.
    """
    out: list[lc.Landing] = []
    wall = None
    pending = None  # the first, non-sticking, impact on the other wall
    for e in traj.events:
        if e.kind != "impact":
            continue
        if pending is not None and e.wall != pending.wall:
            # on to another wall without sticking on the pending one: that was the leap
            out.append(_landing_of(params, pending))
            wall, pending = pending.wall, None
        if e.wall == wall:
            continue
        if _sticking(e):
            out.append(lc.landing_from_trajectory(params, e))
            wall, pending = e.wall, None
        elif pending is None:
            pending = e
    if pending is not None:
        out.append(_landing_of(params, pending))
    return out


def _brute_one(params: ClimberParams, name, value: float, transient_leaps: int,
               record_leaps: int, start: tuple[np.ndarray, int] | None = None
               ) -> dict[str, Any]:
    """Simulate one value; never raises (an exception becomes status 'error')."""
    k = record_leaps
    out: dict[str, Any] = dict(theta=np.full(k, np.nan), z=np.full((k, 3), np.nan),
                               dy=np.full(k, np.nan), leap_time=np.full(k, np.nan),
                               corner=np.full(k, -1, dtype=int), period=-1, dy_leap=math.nan,
                               gait="error", status="error", message="", ok=False)
    try:
        p = apply(params, name, value)
        if start is not None:
            p = lc.section_start(p, start[0], start[1])
        leaps = transient_leaps + record_leaps + 1
        traj = simulate(p, leaps=leaps, record=False)
        summary = metrics.summarize(traj)
        lands = landings(p, traj)
    except Exception as exc:  # an invalid design or a failure inside the simulator
        out["message"] = f"{type(exc).__name__}: {exc}"
        return out
    out["status"], out["message"], out["gait"] = traj.status.value, traj.message, summary.gait
    # a bounce that sends the robot back to the wall it left counts as a leap of the
    # simulator but not as a landing, so a chaotic gait has fewer landings than leaps
    complete = (traj.status.value == "completed" and traj.stats.get("leaps", 0) >= leaps
                and len(lands) > k)
    out["ok"] = bool(complete)
    if complete:
        out["period"], out["dy_leap"] = int(summary.period), float(summary.dy_leap)
    elif traj.status.value == "completed":
        out["gait"] = f"too few landings ({len(lands)} in {traj.stats.get('leaps', 0)} leaps)"
    first = max(1, len(lands) - k) if complete else max(1, transient_leaps)
    for j, i in enumerate(range(first, min(first + k, len(lands)))):
        out["theta"][j] = lands[i].z[0]
        out["z"][j] = lands[i].z
        out["dy"][j] = lands[i].y_com - lands[i - 1].y_com
        out["leap_time"][j] = lands[i].t - lands[i - 1].t
        out["corner"][j] = lands[i].corner
    return out


def _brute_star(args):
    return _brute_one(*args)


def brute_force(params: ClimberParams, name: str | ParameterPath, values: Sequence[float], *,
                transient_leaps: int = 60, record_leaps: int = 16,
                events_per_leap: float | None = 50.0, follow: bool = False,
                processes: int | None = 1,
                progress: Callable[[int, int], None] | None = None) -> BruteForceResult:
    """Simulate each value of parameter ``name`` and record the steady Poincaré values of
    the last ``record_leaps`` landings after ``transient_leaps``.

    Every run starts from the default start (released from rest), or with ``follow``
    from the previous value's last landing (a sweep that stays on one attractor as long
    as it exists and so shows coexisting gaits and hysteresis; it runs sequentially).
    ``events_per_leap`` caps ``tolerances.max_events`` at that many events per requested
    leap (a run that needs more ends as ``max_events``, recorded as failed), so that a
    design with an event storm cannot stall the sweep; None keeps the tolerance as it is.
    ``processes`` > 1 spreads the values over that many worker processes (None: all
    cores).  Invalid designs and failed runs are recorded (``ok`` False, ``status``,
    ``message``), never raised.  ``progress(done, total)`` is called after each value.
    """
    values = np.asarray(values, dtype=float)
    if events_per_leap is not None:
        cap = max(10.0, events_per_leap * (transient_leaps + record_leaps))
        params = ClimberParams.from_dict(
            {"tolerances": {"max_events": min(cap, params.tolerances.max_events)}}, base=params)
    jobs = [(params, name, float(v), int(transient_leaps), int(record_leaps)) for v in values]
    if processes is None:
        processes = os.cpu_count() or 1
    tick = progress or (lambda done, total: None)
    rows: list[dict[str, Any]] = []
    if follow:
        start = None
        for job in jobs:
            row = _brute_one(*job, start=start)
            if not row["ok"] and start is not None:  # the attractor is gone: from rest
                row = _brute_one(*job)
            rows.append(row)
            tick(len(rows), len(jobs))
            start = (row["z"][-1], int(row["corner"][-1])) if row["ok"] else None
    elif processes > 1 and len(jobs) > 1:
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=processes) as pool:
            # pool.map yields in order; small chunks keep the bar moving
            for row in pool.map(_brute_star, jobs, chunksize=max(1, len(jobs) // (8 * processes))):
                rows.append(row)
                tick(len(rows), len(jobs))
    else:
        for job in jobs:
            rows.append(_brute_star(job))
            tick(len(rows), len(jobs))
    n, k = len(rows), int(record_leaps)

    def stack(key, dtype, shape):
        return np.array([r[key] for r in rows], dtype=dtype).reshape(shape)

    return BruteForceResult(
        name=_label(name), unit=parameter_unit(name), values=values,
        theta=stack("theta", float, (n, k)), z=stack("z", float, (n, k, 3)),
        corner=stack("corner", int, (n, k)), dy=stack("dy", float, (n, k)),
        leap_time=stack("leap_time", float, (n, k)), period=stack("period", int, (n,)),
        dy_leap=stack("dy_leap", float, (n,)), gait=stack("gait", object, (n,)),
        status=stack("status", object, (n,)), message=stack("message", object, (n,)),
        ok=stack("ok", bool, (n,)), start="follow" if follow else "rest")


# -- continuation -----------------------------------------------------------------------

@dataclass
class Branch:
    """A continued branch of period-``period`` orbits (fixed points of P^period).

    Only converged points are stored.  ``orbit[i]`` holds the ``period`` landings of the
    orbit (mirror-normalised section points; ``z[i] = orbit[i, 0]``), ``corners[i]``
    their landing corners (indices into ``model.CORNERS``, as right-wall corners),
    ``multipliers[i]`` the eigenvalues of DP^period (largest modulus first) and
    ``sequence[i]`` the orbit's contact events, one string per leap (see
    :func:`orbit_events`).  ``end`` says why the branch stopped (empty when it reached
    the last value); ``parent`` is the index of the branch it doubled from.
    """

    name: str
    period: int
    values: np.ndarray
    z: np.ndarray
    orbit: np.ndarray
    corners: np.ndarray
    dy_leap: np.ndarray
    multipliers: np.ndarray
    sequence: list[tuple[str, ...]] = field(default_factory=list)
    end: str = ""
    parent: int | None = None

    @property
    def stable(self) -> np.ndarray:
        """max |multiplier| < 1 at each point."""
        if len(self.values) == 0:
            return np.zeros(0, dtype=bool)
        return np.max(np.abs(self.multipliers), axis=1) < 1.0

    @property
    def theta(self) -> np.ndarray:
        """(m, period) landing angles along the orbit (rad)."""
        return self.orbit[..., 0]

    def __len__(self) -> int:
        return len(self.values)


@dataclass
class Bifurcation:
    """A located bifurcation (or the end) of a branch.

    kind: ``period-doubling``, ``fold``, ``neimark-sacker`` or ``branch-end``.
    ``value`` is the located parameter value and ``bracket`` the final interval around
    it (the test function changes sign across it); ``multipliers`` are those of
    DP^period at ``value`` (or, if Newton fails there, at the bracket's near end),
    ``multipliers_before`` / ``multipliers_after`` those at the bracket's end on the side
    the branch came from / went to.  ``smooth`` is False when the critical multiplier
    jumps across the critical value instead of passing through it, which happens where
    the orbit's contact sequence changes (``sequence_before`` / ``sequence_after``, one
    string per leap): a border-collision bifurcation of the piecewise-smooth map.
    """

    kind: str
    name: str
    value: float
    bracket: tuple[float, float]
    period: int
    corner: int
    z: np.ndarray
    multipliers: np.ndarray
    multipliers_before: np.ndarray
    multipliers_after: np.ndarray
    branch: int
    smooth: bool = True
    sequence_before: tuple[str, ...] = ()
    sequence_after: tuple[str, ...] = ()
    note: str = ""

    def describe(self) -> str:
        """One line: kind, value, bracket and multipliers."""
        def fmt(m):
            return ", ".join(_fmt_complex(x) for x in m)
        kind = self.kind if self.smooth else f"{self.kind} (non-smooth)"
        text = (f"{kind} of the period-{self.period} orbit at {self.name} = {self.value:.7g} "
                f"(bracket {self.bracket[0]:.8g} .. {self.bracket[1]:.8g}); multipliers "
                f"[{fmt(self.multipliers)}]")
        if not self.smooth or self.kind == "branch-end":
            text += (f"; before [{fmt(self.multipliers_before)}], "
                     f"after [{fmt(self.multipliers_after)}]")
        return text + (f"; {self.note}" if self.note else "")


def _fmt_complex(x: complex) -> str:
    x = complex(x)
    if not np.isfinite(x):
        return "nan"
    if abs(x.imag) < 1e-9:
        return f"{x.real:+.4f}"
    return f"{x.real:+.4f}{x.imag:+.4f}i"


@dataclass
class ContinuationResult:
    """Branches followed and bifurcations located along parameter ``name``."""

    name: str
    unit: str
    branches: list[Branch] = field(default_factory=list)
    bifurcations: list[Bifurcation] = field(default_factory=list)

    def period_doublings(self, smooth_only: bool = False) -> list[Bifurcation]:
        """The located period doublings ordered by period (1 -> 2 first), then value."""
        pd = [b for b in self.bifurcations if b.kind == "period-doubling"
              and (b.smooth or not smooth_only)]
        return sorted(pd, key=lambda b: (b.period, b.value))

    def cascade(self) -> list[Bifurcation]:
        """The chain of doublings 1 -> 2 -> 4 -> ... (the first of each period)."""
        chain: list[Bifurcation] = []
        for b in self.period_doublings():
            if b.period == 2 ** len(chain):
                chain.append(b)
        return chain

    def feigenbaum(self) -> np.ndarray:
        """Ratios (p_k - p_{k-1}) / (p_{k+1} - p_k) of the cascade's doublings (empty with
        fewer than three)."""
        return feigenbaum_ratios([b.value for b in self.cascade()])

    def to_xarray(self):
        """A dict ``{"period-<n>[#k]": xarray.Dataset}`` of the branches; needs xarray."""
        xr = _xarray()
        out = {}
        for k, br in enumerate(self.branches):
            key = f"period-{br.period}" + (f"#{k}" if any(
                b.period == br.period for b in self.branches[:k]) else "")
            out[key] = xr.Dataset(
                {"z": (("value", "coord"), br.z),
                 "theta": (("value", "landing"), br.theta, {"units": "rad"}),
                 "corner": (("value", "landing"), br.corners),
                 "dy_leap": (("value",), br.dy_leap, {"units": "m"}),
                 "multiplier_re": (("value", "k"), br.multipliers.real),
                 "multiplier_im": (("value", "k"), br.multipliers.imag),
                 "stable": (("value",), br.stable)},
                coords={self.name: ("value", br.values),
                        "coord": ["theta", "theta_dot", "varphi"]},
                attrs={"period": br.period, "end": br.end, "units": self.unit})
        return out


def feigenbaum_ratios(values: Sequence[float]) -> np.ndarray:
    """delta_k = (p_k - p_{k-1}) / (p_{k+1} - p_k) for successive doubling values p_k
    (Feigenbaum's delta = 4.669... for a smooth unimodal cascade)."""
    p = np.asarray(values, dtype=float)
    if p.size < 3:
        return np.zeros(0)
    return (p[1:-1] - p[:-2]) / (p[2:] - p[1:-1])


@dataclass
class _Point:
    """One converged fixed point of P^period with its Jacobian and orbit."""

    value: float
    z: np.ndarray
    J: np.ndarray
    mult: np.ndarray
    dy: float
    orbit: np.ndarray
    corners: tuple[int, ...]
    sequence: tuple[str, ...]

    @property
    def corner(self) -> int:
        return self.corners[0]

    def rolled(self, j: int) -> "_Point":
        """The same orbit started at its j-th landing (same multipliers)."""
        if j == 0:
            return self
        n = len(self.corners)
        order = [(k + j) % n for k in range(n)]
        return _Point(self.value, self.orbit[j].copy(), self.J, self.mult, self.dy,
                      self.orbit[order], tuple(self.corners[k] for k in order),
                      tuple(self.sequence[k] for k in order))


def _scaled(params: ClimberParams, dz: np.ndarray) -> float:
    return float(np.max(np.abs(np.asarray(dz) / np.array([1.0, params.drive.omega, 1.0]))))


def _orbit_info(p: ClimberParams, z: np.ndarray, corner: int, period: int
                ) -> tuple[np.ndarray, tuple[int, ...], tuple[str, ...]]:
    """The orbit's ``period`` landings from ``z``, their corners and contact events."""
    pts, corners = [np.asarray(z, dtype=float)], [corner]
    for _ in range(period - 1):
        land, _ = lc.return_map(p, pts[-1], corners[-1])
        pts.append(land.z)
        corners.append(land.corner)
    seq = tuple(" ".join(leap) for leap in orbit_events(p, z, corner, period))
    return np.array(pts), tuple(corners), seq


def _solve(params: ClimberParams, name, value: float, guess: np.ndarray, corner: int,
           period: int, tol: float) -> _Point | str:
    """Newton for P^period at ``value`` from ``guess``: the point, or why it failed.

    A period-2n solution that is the period-n orbit run twice counts as a failure
    ("collapsed"), so that a doubled branch never silently turns into its parent.
    """
    try:
        p = apply(params, name, value)
        fp = lc.find_fixed_point(p, guess, corner, period=period, tol=tol, max_iter=10,
                                 min_damping=1e-2, stall_after=4, check_border=True)
        if not fp.converged:
            return f"Newton did not converge at {value:.8g}: {fp.message}"
        J = lc.jacobian_fd(p, fp.z, corner, n=period, check_border=True)
        orbit, corners, seq = _orbit_info(p, fp.z, corner, period)
    except lc.MapError as exc:
        return f"the map is undefined near the orbit at {value:.8g}: {exc}"
    except (ParameterError, np.linalg.LinAlgError) as exc:
        return f"{type(exc).__name__} at {value:.8g}: {exc}"
    if not np.all(np.isfinite(J)):
        return f"non-finite Jacobian at {value:.8g}"
    if period > 1 and period % 2 == 0 and _scaled(p, orbit[period // 2] - orbit[0]) < 1e-7:
        return f"collapsed onto the period-{period // 2} orbit at {value:.8g}"
    return _Point(float(value), fp.z.copy(), J, lc.floquet(J), fp.dy_per_leap, orbit,
                  corners, seq)


def _aligned(p: ClimberParams, pt: _Point, ref: _Point) -> _Point:
    """``pt`` read from the landing that keeps its whole orbit nearest ``ref``'s (a
    landing that changed corner keeps its place in the orbit)."""
    n = len(pt.corners)
    if n == 1:
        return pt
    dist = [sum(_scaled(p, pt.orbit[(k + j) % n] - ref.orbit[k]) for k in range(n))
            for j in range(n)]
    return pt.rolled(int(np.argmin(dist)))


def _domain_failure(why: str) -> bool:
    """Did Newton fail because an orbit left the map's domain (a landing changed corner
    or stopped sticking), rather than by not converging or at a border?  (Reads the
    wording of limitcycle's MapError messages for these two cases.)"""
    return "landing corner" in why or "no sticking landing" in why


def _solve_near(params, name, value: float, ref: _Point, period: int, tol: float,
                guesses: Sequence[np.ndarray] = (), images: bool = True) -> _Point | str:
    """Newton at ``value`` for the orbit near ``ref``: from each of ``guesses`` (with
    ref's corner), then from each landing of ref's orbit with its own corner (Newton on
    P^n is most fragile from the landing nearest a border), then, with ``images``, from
    the images of ref's start under the map at ``value``, each with the corner it lands
    on: this follows an orbit across a border where one of its landings changes corner.
    The point is returned aligned with ``ref`` (see :func:`_aligned`)."""
    primary = [(np.asarray(g, dtype=float), ref.corner) for g in guesses] or [(ref.z, ref.corner)]
    rolls = [(ref.orbit[j], ref.corners[j]) for j in range(1, period)]
    why = "no guess"
    try:
        p = apply(params, name, value)
    except ParameterError as exc:
        return f"ParameterError at {value:.8g}: {exc}"

    def attempt(z, c):
        nonlocal why
        pt = _solve(params, name, value, z, c, period, tol)
        if isinstance(pt, str):
            why = pt
            return None
        return _aligned(p, pt, ref)

    for z, c in primary:
        pt = attempt(z, c)
        if pt is not None:
            return pt
    # the other landings, and the images, help only where an orbit left the map's domain
    for z, c in (rolls if _domain_failure(why) else []):
        pt = attempt(z, c)
        if pt is not None:
            return pt
    if images and _domain_failure(why):
        z, c = ref.z, ref.corner
        for _ in range(period):
            try:
                land, _ = lc.return_map(p, z, c)
            except lc.MapError as exc:
                return f"{why}; {exc}"
            z, c = land.z, land.corner
            pt = attempt(z, c)
            if pt is not None:
                return pt
    return why


def _pd_test(pt: _Point) -> float:
    return float(np.real(np.linalg.det(pt.J + np.eye(3))))


def _fold_test(pt: _Point) -> float:
    return float(np.real(np.linalg.det(pt.J - np.eye(3))))


def _ns_test(pt: _Point) -> float:
    cplx = [m for m in pt.mult if abs(m.imag) > 1e-9 * max(1.0, abs(m))]
    return float(abs(cplx[0])) - 1.0 if cplx else math.nan


_TESTS: dict[str, Callable[[_Point], float]] = {
    "period-doubling": _pd_test, "fold": _fold_test, "neimark-sacker": _ns_test}
_CRITICAL = {"period-doubling": -1.0, "fold": 1.0, "neimark-sacker": 1.0}


def _critical_value(kind: str, mult: np.ndarray) -> float:
    """The multiplier a test function watches: the real one nearest -1 (+1), or the
    modulus of the complex pair (NaN if there is none)."""
    mult = np.asarray(mult)
    if kind == "neimark-sacker":
        cplx = [abs(m) for m in mult if abs(m.imag) > 1e-9]
        return float(max(cplx)) if cplx else math.nan
    real = [m.real for m in mult if abs(m.imag) <= 1e-9]
    if not real:
        return math.nan
    c = _CRITICAL[kind]
    return float(min(real, key=lambda r: abs(r - c)))


def _solve_between(params, name, v: float, a: _Point, b: _Point, period: int, tol: float
                   ) -> _Point | str:
    """Newton at v (between a and b) from the interpolated guess, then near a, then b;
    the point is aligned with a."""
    w = (v - a.value) / (b.value - a.value) if b.value != a.value else 0.0
    guesses = [(1 - w) * a.z + w * b.z] if a.corners == b.corners else []
    pt = _solve_near(params, name, v, a, period, tol, guesses, images=False)
    if isinstance(pt, str):
        pt = _solve_near(params, name, v, b, period, tol, images=False)
        if not isinstance(pt, str):
            pt = _aligned(apply(params, name, v), pt, a)
    return pt


def locate(params: ClimberParams, name, a: _Point, b: _Point, period: int,
           test: Callable[[_Point], float], *, rtol: float = 1e-5, tol: float = 1e-10,
           max_iter: int = 40) -> tuple[float, _Point, _Point, _Point | None]:
    """Locate the zero of ``test`` between the continued points ``a`` and ``b`` (whose
    signs differ) on the parameter: safeguarded false position (Illinois; bisection
    whenever the bracket does not halve) to a bracket narrower than ``rtol`` * |value|.
    Returns (value, point on a's side, point on b's side, point at value or None)."""
    fa, fb = test(a), test(b)
    ga, gb = fa, fb  # the (Illinois-weighted) values the next secant uses
    bisect = False
    for _ in range(max_iter):
        width = abs(b.value - a.value)
        if width <= rtol * max(abs(a.value), abs(b.value), 1e-12):
            break
        v = 0.5 * (a.value + b.value)
        if not bisect and gb != ga:
            secant = b.value - gb * (b.value - a.value) / (gb - ga)
            lo, hi = sorted((a.value, b.value))
            if lo + 0.01 * width < secant < hi - 0.01 * width:
                v = secant
        pt = _solve_between(params, name, v, a, b, period, tol)
        for w in (0.25, 0.75):  # a border's finite-difference blur: step around it
            if not isinstance(pt, str):
                break
            pt = _solve_between(params, name, a.value + w * (b.value - a.value), a, b, period,
                                tol)
        if isinstance(pt, str):
            break
        f = test(pt)
        if not math.isfinite(f):
            break
        if (f > 0) == (fa > 0):
            a, fa, ga = pt, f, f
            gb *= 0.5
        else:
            b, fb, gb = pt, f, f
            ga *= 0.5
        bisect = abs(b.value - a.value) > 0.5 * width
    if a.sequence != b.sequence:  # a jump at a border, not a zero: take the middle
        v = 0.5 * (a.value + b.value)
    else:
        v = a.value if fa == fb else a.value - fa * (b.value - a.value) / (fb - fa)
    at = _solve_between(params, name, v, a, b, period, tol)
    return float(v), a, b, (None if isinstance(at, str) else at)


def _bifurcation(kind, name, value, a: _Point, b: _Point, at: _Point | None, period,
                 branch) -> Bifurcation:
    ref = at if at is not None else a
    ca, cb = _critical_value(kind, a.mult), _critical_value(kind, b.mult)
    jump = abs(ca - cb) if math.isfinite(ca) and math.isfinite(cb) else math.inf
    smooth = a.sequence == b.sequence and a.corners == b.corners and jump < 0.05
    note = {"period-doubling": "a real multiplier passes -1",
            "fold": "a real multiplier passes +1",
            "neimark-sacker": "a complex pair crosses the unit circle"}[kind]
    if not smooth:
        la, lb = leading_multiplier(a.mult), leading_multiplier(b.mult)
        note = (f"the leading multiplier sign(Re)|lambda| jumps from {la:+.4f} to {lb:+.4f} "
                "across the bracket" + (" where the orbit's contact sequence changes"
                                        if a.sequence != b.sequence else ""))
    return Bifurcation(kind=kind, name=_label(name), value=float(value),
                       bracket=(float(a.value), float(b.value)), period=period,
                       corner=ref.corner, z=ref.z.copy(), multipliers=ref.mult.copy(),
                       multipliers_before=a.mult.copy(), multipliers_after=b.mult.copy(),
                       branch=branch, smooth=smooth, sequence_before=a.sequence,
                       sequence_after=b.sequence, note=note)


def _predict(points: list[_Point], v: float, secant: bool) -> list[np.ndarray]:
    last = points[-1]
    guesses = []
    if secant and len(points) >= 2 and points[-2].corners == last.corners:
        prev = points[-2]
        guesses.append(last.z + (last.z - prev.z) * (v - last.value) / (last.value - prev.value))
    guesses.append(last.z)
    return guesses


def continue_branch(params: ClimberParams, name: str | ParameterPath, values: Sequence[float],
                    z0: np.ndarray, corner: int, *, period: int = 1, tol: float = 1e-10,
                    locate_rtol: float = 1e-5, secant: bool = True, max_halvings: int = 3,
                    result: ContinuationResult | None = None, parent: int | None = None,
                    switch: bool = True, max_period: int = 8, both_sides: bool = True,
                    log: Callable[[str], None] | None = None,
                    progress: Callable[[int, int, int], None] | None = None
                    ) -> ContinuationResult:
    """Follow the period-``period`` orbit (a fixed point of P^period) from ``z0`` landing
    on ``corner`` at ``values[0]`` through ``values`` in order, and locate the
    bifurcations between steps.

    The next Newton guess is the secant extrapolation of the last two points, then the
    last point, then the last point's images under the map at the new value (which
    carries an orbit across a border where one of its landings changes corner).  A step
    that still fails is halved up to ``max_halvings`` times before the branch is declared
    ended (the end is then bisected and classified).  At a period doubling, with
    ``switch`` and while 2 * period <= ``max_period``, the doubled branch is started and
    followed over the rest of ``values`` and, with ``both_sides``, also back through the
    doubling (which shows whether it is subcritical: then the doubled orbit found is the
    stable one beyond a fold, and the way back reaches that fold).  Appends to
    ``result`` (a new one by default) and returns it.  ``progress(period, done, total)``
    is called after each value of ``values`` (for a progress bar; each branch restarts it).
    """
    _check_section(params)
    values = np.asarray(values, dtype=float)
    if result is None:
        result = ContinuationResult(_label(name), parameter_unit(name))
    say = log or (lambda msg: None)
    idx = len(result.branches)
    points: list[_Point] = []
    end = ""
    fail_value = math.nan
    switches: list[Bifurcation] = []
    for done, v in enumerate(values):
        if progress is not None:
            progress(period, done, len(values))
        targets = [float(v)]
        while targets:
            target = targets[-1]
            pt: _Point | str = "no guess"
            if not points:
                pt = _solve(params, name, target, np.asarray(z0, dtype=float), corner, period, tol)
            else:
                pt = _solve_near(params, name, target, points[-1], period, tol,
                                 _predict(points, target, secant), images=False)
            if isinstance(pt, str) and points:
                if len(targets) <= max_halvings:  # a shorter step first
                    targets.append(0.5 * (points[-1].value + target))
                    continue
                # last resort, next to the last point: the orbit read from its images
                # under the map (it crosses a border where a landing changes corner)
                pt = _solve_near(params, name, target, points[-1], period, tol)
                if not isinstance(pt, str):
                    say(f"period-{period} orbit: landing corners "
                        f"{[model.CORNERS[c] for c in pt.corners]} at {_label(name)} = "
                        f"{target:.7g}")
            if isinstance(pt, str):
                end, fail_value = pt, target
                break
            targets.pop()
            if points:
                a = points[-1]
                for kind, test in _TESTS.items():
                    fa, fb = test(a), test(pt)
                    if not (math.isfinite(fa) and math.isfinite(fb)) or (fa > 0) == (fb > 0):
                        continue
                    val, lo, hi, at = locate(params, name, a, pt, period, test,
                                             rtol=locate_rtol, tol=tol)
                    bif = _bifurcation(kind, name, val, lo, hi, at, period, idx)
                    result.bifurcations.append(bif)
                    say(bif.describe())
                    if kind == "period-doubling":
                        switches.append(bif)
            points.append(pt)
        if end:
            break
    if progress is not None:
        progress(period, len(values), len(values))
    branch = Branch(name=_label(name), period=period,
                    values=np.array([q.value for q in points]),
                    z=np.array([q.z for q in points]).reshape(-1, 3),
                    orbit=np.array([q.orbit for q in points]).reshape(-1, period, 3),
                    corners=np.array([q.corners for q in points], dtype=int).reshape(-1, period),
                    dy_leap=np.array([q.dy for q in points]),
                    multipliers=np.array([q.mult for q in points]).reshape(-1, 3),
                    sequence=[q.sequence for q in points], end=end, parent=parent)
    result.branches.append(branch)
    if end and points:
        bif = _branch_end(params, name, points[-1], fail_value, period, idx, end, tol,
                          locate_rtol)
        if "collapsed" in bif.note:  # back at the doubling it was born at: no new point
            branch.end = f"meets its period-{period // 2} parent (the doubling): {end}"
            say(f"period-{period} branch ends on its parent near {bif.value:.7g}")
        else:
            result.bifurcations.append(bif)
            say(bif.describe())
    elif end:
        say(f"period-{period} branch: no start at {values[0]:.7g}: {end}")
    if switch and 2 * period <= max_period:
        for bif in switches:
            _switch(params, name, values, bif, period, result, tol=tol,
                    locate_rtol=locate_rtol, max_period=max_period, parent=idx, log=log,
                    both_sides=both_sides, progress=progress)
    return result


def _branch_end(params, name, last: _Point, v_fail, period, idx, why, tol, rtol
                ) -> Bifurcation:
    """Bisect the value where the branch stops (to ``rtol``, at most 1e-4, relative:
    Newton near a fold converges slowly, so this is coarser than a located crossing),
    then classify the end."""
    rtol = max(rtol, 1e-4)
    lo_v, hi_v = last.value, float(v_fail)
    for _ in range(40):
        if abs(hi_v - lo_v) <= rtol * max(abs(lo_v), abs(hi_v), 1e-12):
            break
        mid = 0.5 * (lo_v + hi_v)
        pt = _solve_near(params, name, mid, last, period, tol)
        if isinstance(pt, str):
            hi_v, why = mid, pt
        else:
            lo_v, last = mid, pt
    crit = _critical_value("fold", last.mult)
    near_one = math.isfinite(crit) and abs(crit - 1.0) < 0.15
    kind = "fold" if near_one else "branch-end"
    note = ("the branch ends with a real multiplier near +1 (a fold: it meets an unstable "
            "branch and turns back)" if near_one else
            "the branch ends with no multiplier near +1 (a non-smooth end: grazing, a "
            "change of landing corner, or a collapse)") + f"; {why}"
    return Bifurcation(kind=kind, name=_label(name), value=float(lo_v),
                       bracket=(float(lo_v), float(hi_v)), period=period, corner=last.corner,
                       z=last.z.copy(), multipliers=last.mult.copy(),
                       multipliers_before=last.mult.copy(),
                       multipliers_after=np.full(3, np.nan + 0j), branch=idx,
                       smooth=near_one, sequence_before=last.sequence, note=note)


def _switch(params, name, values, bif: Bifurcation, period: int, result: ContinuationResult,
            *, tol, locate_rtol, max_period, parent, log, both_sides=True,
            progress=None) -> None:
    """Start the period-2n branch at a period doubling of the period-n one and follow it.

    Guesses, at the first grid value past the doubling (on the side where the n-orbit
    is unstable first, then on the other): the state after iterating the map from the
    n-orbit plus a small step along the eigenvector of the multiplier nearest -1 (it
    lands on the 2n-orbit when that is an attractor, and suits a non-smooth doubling),
    then the n-orbit plus steps along that eigenvector.
    """
    say = log or (lambda msg: None)
    parent_branch = result.branches[parent]
    v_pd = bif.value
    after = bif.bracket[1]
    forward = [float(v) for v in values if (v - v_pd) * (after - v_pd) > 0]
    backward = [float(v) for v in values[::-1] if (v - v_pd) * (after - v_pd) < 0]
    for side in (forward, backward):
        if not side:
            continue
        v1 = side[0]
        guess, corner = bif.z, bif.corner
        if len(parent_branch):  # the parent's own point there, if it was continued there
            i = int(np.argmin(np.abs(parent_branch.values - v1)))
            if abs(parent_branch.values[i] - v1) <= 1e-12 * max(1.0, abs(v1)):
                guess, corner = parent_branch.z[i], int(parent_branch.corners[i, 0])
        ref = _solve(params, name, v1, guess, corner, period, tol)
        if isinstance(ref, str):
            continue
        p1 = apply(params, name, v1)
        ev, vec = np.linalg.eig(ref.J)
        i = int(np.argmin(np.abs(ev + 1.0)))
        direction = np.real(vec[:, i])
        direction = direction / max(_scaled(p1, direction), 1e-300)  # unit in scaled units
        dv = abs(v1 - v_pd) / max(abs(v_pd), 1e-12)
        guesses = [ref.z + s * a * direction for a in (3 * math.sqrt(dv), 1e-2, 3e-2, 1e-3)
                   for s in (1.0, -1.0)]
        try:  # iterate the map: the attractor nearby, if the 2n-orbit is one
            z, c = ref.z + 1e-3 * direction, ref.corner
            for k in range(40 * period + 8):
                land, _ = lc.return_map(p1, z, c)
                z, c = land.z, land.corner
                if k >= 40 * period and c == ref.corner:
                    guesses.insert(0, z)
                    break
        except lc.MapError:
            pass
        for guess in guesses:
            pt = _solve(params, name, v1, guess, ref.corner, 2 * period, tol)
            if isinstance(pt, str):
                continue
            if _scaled(p1, pt.z - ref.z) < 1e-6:
                continue  # Newton went back to the n-orbit
            say(f"period-{2 * period} branch started at {_label(name)} = {v1:.7g}")
            continue_branch(params, name, side, pt.z, ref.corner, period=2 * period, tol=tol,
                            locate_rtol=locate_rtol, result=result, parent=parent,
                            max_period=max_period, log=log, both_sides=both_sides,
                            progress=progress)
            if both_sides:
                # and back through the doubling: a supercritical doubling's orbit shrinks
                # onto its parent there; a subcritical one's goes on to a fold
                back = sorted((float(v) for v in values if (v - v1) * (v_pd - v1) > 0),
                              key=lambda v: abs(v - v1))
                if back:
                    say(f"period-{2 * period} branch followed back from {_label(name)} = "
                        f"{v1:.7g}")
                    continue_branch(params, name, [v1] + back, pt.z, ref.corner,
                                    period=2 * period, tol=tol, locate_rtol=locate_rtol,
                                    result=result, parent=parent, max_period=max_period,
                                    log=log, both_sides=both_sides, progress=progress)
            return
    say(f"no period-{2 * period} orbit found next to the doubling at {v_pd:.7g}")


def continue_period1(params: ClimberParams, name: str | ParameterPath, values: Sequence[float],
                     *, z0: np.ndarray | None = None, corner: int | None = None,
                     switch: bool = True, max_period: int = 8, both_sides: bool = True,
                     tol: float = 1e-10, locate_rtol: float = 1e-5, warmup_leaps: int = 40,
                     log: Callable[[str], None] | None = None,
                     progress: Callable[[int, int, int], None] | None = None
                     ) -> ContinuationResult:
    """Continue the symmetric period-1 gait over ``values`` (in the order given).

    The first guess is ``(z0, corner)`` or, by default, the simulator's state after
    ``warmup_leaps`` leaps at ``values[0]``.  Period doublings, folds and Neimark-Sacker
    points are located to ``locate_rtol`` relative; with ``switch`` the period-doubled
    branches are followed too, up to period ``max_period`` (and with ``both_sides`` also
    back through their doubling, see :func:`continue_branch`).  ``log`` receives one
    line per located point, ``progress`` is passed to :func:`continue_branch`.
    """
    _check_section(params)
    values = np.asarray(values, dtype=float)
    if z0 is None or corner is None:
        try:
            z0, corner = lc.guess_from_simulation(apply(params, name, values[0]), warmup_leaps)
        except (lc.MapError, ParameterError) as exc:  # no gait to start from: an empty result
            result = ContinuationResult(_label(name), parameter_unit(name))
            result.branches.append(Branch(
                name=_label(name), period=1, values=np.zeros(0), z=np.zeros((0, 3)),
                orbit=np.zeros((0, 1, 3)), corners=np.zeros((0, 1), dtype=int),
                dy_leap=np.zeros(0), multipliers=np.zeros((0, 3), dtype=complex),
                end=f"no period-1 gait to start from at {values[0]:.7g}: {exc}"))
            if log:
                log(result.branches[0].end)
            return result
    return continue_branch(params, name, values, z0, corner, period=1, tol=tol,
                           locate_rtol=locate_rtol, switch=switch, max_period=max_period,
                           both_sides=both_sides, log=log, progress=progress)


# -- the gait on an orbit ---------------------------------------------------------------

def orbit_events(params: ClimberParams, z: np.ndarray, corner: int, leaps: int) -> list[list[str]]:
    """The contact events of ``leaps`` leaps from section point ``z`` (on the right
    wall), one list per leap, each read as a leap from the right wall to the left one
    (a leap from the left wall is mirrored): e.g. ``["liftoff bottom-right@right",
    "impact top-right@right", "liftoff top-right@right", "impact bottom-left@left"]``.

    A leap ends, as in :func:`dynaclimb.limitcycle.return_map`, at the first impact on the other wall after
    which a corner sticks.  An impact after which the corner does not stay on the wall
    is written ``impact*`` (a bounce: with e = 0 the wall would have to pull).
    """
    p = lc.section_start(params, z, corner)
    t_end = p.start.t0 + (leaps + 2) * 2 * math.pi / params.drive.omega
    traj = simulate(p, leaps=leaps + 1, t_end=t_end, record=False)
    out: list[list[str]] = [[]]
    wall_from = "right"
    for e in traj.events:
        if e.kind not in ("impact", "touchdown", "liftoff", "stick", "slip") or e.corner is None:
            continue
        c, wall = model.CORNERS.index(e.corner), e.wall
        if wall_from == "left":  # mirror: read the leap as one from the right wall
            c, wall = c ^ 1, ("right" if e.wall == "left" else "left")
        kind = e.kind
        if kind in ("impact", "touchdown") and e.mode_after == "flight":
            kind += "*"
        out[-1].append(f"{kind} {model.CORNERS[c]}@{wall}")
        if e.wall != wall_from and _sticking(e):
            wall_from = e.wall
            if len(out) >= leaps:
                break
            out.append([])
    return out


# -- summaries --------------------------------------------------------------------------

def leading_multiplier(mult: np.ndarray) -> float:
    """sign(Re lambda) |lambda| of the multiplier of largest modulus: continuous where a
    complex pair meets the real axis, and it passes -1 at a period doubling, +1 at a
    fold, and reaches |1| at a Neimark-Sacker point."""
    mult = np.asarray(mult)
    m = mult[int(np.argmax(np.abs(mult)))]
    return float(math.copysign(abs(m), m.real))
