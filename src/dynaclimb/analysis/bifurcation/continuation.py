"""Natural-parameter continuation of periodic orbits, bifurcation location, branch switching."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from dynaclimb.analysis import limitcycle as lc
from dynaclimb.model import kinematics as model
from dynaclimb.params import ClimberParams, ParameterError
from dynaclimb.simulation import check_engine
from dynaclimb.analysis.bifurcation.family import (
    ParameterPath,
    _check_section,
    _label,
    apply,
    parameter_unit,
)
from dynaclimb.analysis.bifurcation.orbits import orbit_events
from dynaclimb.analysis.bifurcation.results import (
    Bifurcation,
    Branch,
    ContinuationResult,
    leading_multiplier,
)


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


def _orbit_info(p: ClimberParams, z: np.ndarray, corner: int, period: int, *, engine: str
                ) -> tuple[np.ndarray, tuple[int, ...], tuple[str, ...]]:
    """The orbit's ``period`` landings from ``z``, their corners and contact events."""
    pts, corners = [np.asarray(z, dtype=float)], [corner]
    for _ in range(period - 1):
        land, _ = lc.return_map(p, pts[-1], corners[-1], engine=engine)
        pts.append(land.z)
        corners.append(land.corner)
    seq = tuple(" ".join(leap) for leap in orbit_events(p, z, corner, period, engine=engine))
    return np.array(pts), tuple(corners), seq


def _solve(params: ClimberParams, name, value: float, guess: np.ndarray, corner: int,
           period: int, tol: float, *, engine: str) -> _Point | str:
    """Newton for P^period at ``value`` from ``guess`` on ``engine``: the point, or why it
    failed.

    A period-2n solution that is the period-n orbit run twice counts as a failure
    ("collapsed"), so that a doubled branch never silently turns into its parent.
    """
    try:
        p = apply(params, name, value)
        fp = lc.find_fixed_point(p, guess, corner, period=period, tol=tol, max_iter=10,
                                 min_damping=1e-2, stall_after=4, check_border=True,
                                 engine=engine)
        if not fp.converged:
            return f"Newton did not converge at {value:.8g}: {fp.message}"
        J = lc.jacobian_fd(p, fp.z, corner, n=period, check_border=True, engine=engine)
        orbit, corners, seq = _orbit_info(p, fp.z, corner, period, engine=engine)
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
                guesses: Sequence[np.ndarray] = (), images: bool = True, *, engine: str
                ) -> _Point | str:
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
        pt = _solve(params, name, value, z, c, period, tol, engine=engine)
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
                land, _ = lc.return_map(p, z, c, engine=engine)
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


def _solve_between(params, name, v: float, a: _Point, b: _Point, period: int, tol: float,
                   *, engine: str) -> _Point | str:
    """Newton at v (between a and b) from the interpolated guess, then near a, then b;
    the point is aligned with a."""
    w = (v - a.value) / (b.value - a.value) if b.value != a.value else 0.0
    guesses = [(1 - w) * a.z + w * b.z] if a.corners == b.corners else []
    pt = _solve_near(params, name, v, a, period, tol, guesses, images=False, engine=engine)
    if isinstance(pt, str):
        pt = _solve_near(params, name, v, b, period, tol, images=False, engine=engine)
        if not isinstance(pt, str):
            pt = _aligned(apply(params, name, v), pt, a)
    return pt


def locate(params: ClimberParams, name, a: _Point, b: _Point, period: int,
           test: Callable[[_Point], float], *, rtol: float = 1e-5, tol: float = 1e-10,
           max_iter: int = 40, engine: str = "auto"
           ) -> tuple[float, _Point, _Point, _Point | None]:
    """Locate the zero of ``test`` between the continued points ``a`` and ``b`` (whose
    signs differ) on the parameter: safeguarded false position (Illinois; bisection
    whenever the bracket does not halve) to a bracket narrower than ``rtol`` * |value|.
    Returns (value, point on a's side, point on b's side, point at value or None).
    ``engine`` ("auto", "compiled" or "reference") runs every return map
    (:func:`dynaclimb.simulation.simulate`)."""
    check_engine(engine)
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
        pt = _solve_between(params, name, v, a, b, period, tol, engine=engine)
        for w in (0.25, 0.75):  # a border's finite-difference blur: step around it
            if not isinstance(pt, str):
                break
            pt = _solve_between(params, name, a.value + w * (b.value - a.value), a, b, period,
                                tol, engine=engine)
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
    at = _solve_between(params, name, v, a, b, period, tol, engine=engine)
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


def _watch(params, name, a: _Point, b: _Point, period: int, idx: int, *, tol: float,
           locate_rtol: float, engine: str) -> list[Bifurcation]:
    """The bifurcations located between consecutive points ``a`` and ``b`` of branch
    ``idx``: one per test function that changes sign between them."""
    found = []
    for kind, test in _TESTS.items():
        fa, fb = test(a), test(b)
        if not (math.isfinite(fa) and math.isfinite(fb)) or (fa > 0) == (fb > 0):
            continue
        val, lo, hi, at = locate(params, name, a, b, period, test, rtol=locate_rtol, tol=tol,
                                 engine=engine)
        found.append(_bifurcation(kind, name, val, lo, hi, at, period, idx))
    return found


def _as_branch(name, period: int, points: list[_Point], end: str, parent: int | None,
               engine: str) -> Branch:
    return Branch(name=_label(name), period=period,
                  values=np.array([q.value for q in points]),
                  z=np.array([q.z for q in points]).reshape(-1, 3),
                  orbit=np.array([q.orbit for q in points]).reshape(-1, period, 3),
                  corners=np.array([q.corners for q in points], dtype=int).reshape(-1, period),
                  dy_leap=np.array([q.dy for q in points]),
                  multipliers=np.array([q.mult for q in points]).reshape(-1, 3),
                  sequence=[q.sequence for q in points], end=end, parent=parent,
                  engine=engine)


def continue_branch(params: ClimberParams, name: str | ParameterPath, values: Sequence[float],
                    z0: np.ndarray, corner: int, *, period: int = 1, tol: float = 1e-10,
                    locate_rtol: float = 1e-5, secant: bool = True, max_halvings: int = 3,
                    result: ContinuationResult | None = None, parent: int | None = None,
                    switch: bool = True, max_period: int = 8, both_sides: bool = True,
                    log: Callable[[str], None] | None = None,
                    progress: Callable[[int, int, int], None] | None = None,
                    engine: str = "auto") -> ContinuationResult:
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
    ``engine`` ("auto", "compiled" or "reference") runs every return map
    (:func:`dynaclimb.simulation.simulate`); each branch records it.
    """
    check_engine(engine)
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
                pt = _solve(params, name, target, np.asarray(z0, dtype=float), corner, period, tol,
                            engine=engine)
            else:
                pt = _solve_near(params, name, target, points[-1], period, tol,
                                 _predict(points, target, secant), images=False, engine=engine)
            if isinstance(pt, str) and points:
                if len(targets) <= max_halvings:  # a shorter step first
                    targets.append(0.5 * (points[-1].value + target))
                    continue
                # last resort, next to the last point: the orbit read from its images
                # under the map (it crosses a border where a landing changes corner)
                pt = _solve_near(params, name, target, points[-1], period, tol, engine=engine)
                if not isinstance(pt, str):
                    say(f"period-{period} orbit: landing corners "
                        f"{[model.CORNERS[c] for c in pt.corners]} at {_label(name)} = "
                        f"{target:.7g}")
            if isinstance(pt, str):
                end, fail_value = pt, target
                break
            targets.pop()
            for bif in (_watch(params, name, points[-1], pt, period, idx, tol=tol,
                               locate_rtol=locate_rtol, engine=engine) if points else []):
                result.bifurcations.append(bif)
                say(bif.describe())
                if bif.kind == "period-doubling":
                    switches.append(bif)
            points.append(pt)
        if end:
            break
    if progress is not None:
        progress(period, len(values), len(values))
    branch = _as_branch(name, period, points, end, parent, engine)
    result.branches.append(branch)
    if end and points:
        bif = _branch_end(params, name, points[-1], fail_value, period, idx, end, tol,
                          locate_rtol, engine=engine)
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
                    both_sides=both_sides, progress=progress, engine=engine)
    return result


def _branch_end(params, name, last: _Point, v_fail, period, idx, why, tol, rtol, *,
                engine: str) -> Bifurcation:
    """Bisect the value where the branch stops (to ``rtol``, at most 1e-4, relative:
    Newton near a fold converges slowly, so this is coarser than a located crossing),
    then classify the end."""
    rtol = max(rtol, 1e-4)
    lo_v, hi_v = last.value, float(v_fail)
    for _ in range(40):
        if abs(hi_v - lo_v) <= rtol * max(abs(lo_v), abs(hi_v), 1e-12):
            break
        mid = 0.5 * (lo_v + hi_v)
        pt = _solve_near(params, name, mid, last, period, tol, engine=engine)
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
            progress=None, engine: str) -> None:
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
        ref = _solve(params, name, v1, guess, corner, period, tol, engine=engine)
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
                land, _ = lc.return_map(p1, z, c, engine=engine)
                z, c = land.z, land.corner
                if k >= 40 * period and c == ref.corner:
                    guesses.insert(0, z)
                    break
        except lc.MapError:
            pass
        for guess in guesses:
            pt = _solve(params, name, v1, guess, ref.corner, 2 * period, tol, engine=engine)
            if isinstance(pt, str):
                continue
            if _scaled(p1, pt.z - ref.z) < 1e-6:
                continue  # Newton went back to the n-orbit
            say(f"period-{2 * period} branch started at {_label(name)} = {v1:.7g}")
            continue_branch(params, name, side, pt.z, ref.corner, period=2 * period, tol=tol,
                            locate_rtol=locate_rtol, result=result, parent=parent,
                            max_period=max_period, log=log, both_sides=both_sides,
                            progress=progress, engine=engine)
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
                                    log=log, both_sides=both_sides, progress=progress,
                                    engine=engine)
            return
    say(f"no period-{2 * period} orbit found next to the doubling at {v_pd:.7g}")


def continue_period1(params: ClimberParams, name: str | ParameterPath, values: Sequence[float],
                     *, z0: np.ndarray | None = None, corner: int | None = None,
                     switch: bool = True, max_period: int = 8, both_sides: bool = True,
                     tol: float = 1e-10, locate_rtol: float = 1e-5, warmup_leaps: int = 40,
                     log: Callable[[str], None] | None = None,
                     progress: Callable[[int, int, int], None] | None = None,
                     engine: str = "auto") -> ContinuationResult:
    """Continue the symmetric period-1 gait over ``values`` (in the order given).

    The first guess is ``(z0, corner)`` or, by default, the simulator's state after
    ``warmup_leaps`` leaps at ``values[0]``.  Period doublings, folds and Neimark-Sacker
    points are located to ``locate_rtol`` relative; with ``switch`` the period-doubled
    branches are followed too, up to period ``max_period`` (and with ``both_sides`` also
    back through their doubling, see :func:`continue_branch`).  ``log`` receives one
    line per located point, ``progress`` is passed to :func:`continue_branch`.  ``engine``
    ("auto", "compiled" or "reference") runs the warm-up and every return map
    (:func:`dynaclimb.simulation.simulate`).
    """
    check_engine(engine)
    _check_section(params)
    values = np.asarray(values, dtype=float)
    if z0 is None or corner is None:
        try:
            z0, corner = lc.guess_from_simulation(apply(params, name, values[0]), warmup_leaps,
                                                  engine=engine)
        except (lc.MapError, ParameterError) as exc:  # no gait to start from: an empty result
            result = ContinuationResult(_label(name), parameter_unit(name))
            result.branches.append(Branch(
                name=_label(name), period=1, values=np.zeros(0), z=np.zeros((0, 3)),
                orbit=np.zeros((0, 1, 3)), corners=np.zeros((0, 1), dtype=int),
                dy_leap=np.zeros(0), multipliers=np.zeros((0, 3), dtype=complex),
                end=f"no period-1 gait to start from at {values[0]:.7g}: {exc}", engine=engine))
            if log:
                log(result.branches[0].end)
            return result
    return continue_branch(params, name, values, z0, corner, period=1, tol=tol,
                           locate_rtol=locate_rtol, switch=switch, max_period=max_period,
                           both_sides=both_sides, log=log, progress=progress, engine=engine)
