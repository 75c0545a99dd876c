"""The limit-cycle section through the compiled engine: return_map, steady_and_floquet and
floquet_map (a stability map over (A, omega) designs), one compiled call each.

The section and its conventions are :mod:`dynaclimb.analysis.limitcycle`'s: z = (theta, theta_dot,
varphi) right after a sticking landing, mirror-normalised to the right wall, a landing
corner index (model.CORNERS) and the leap's CoM rise dy (m).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from dynaclimb.analysis import section
from dynaclimb.analysis.section import MapError
from dynaclimb.params import ClimberParams, ParameterError
from dynaclimb.simulation.compiled import returnmap as _rm
from dynaclimb.simulation.compiled.api import FastPathUnsupported, start_vector
from dynaclimb.simulation.compiled.loop import STATUS
from dynaclimb.simulation.compiled.reasons import MESSAGES, Reason
from dynaclimb.simulation.compiled.layout import applicable, pack
from dynaclimb.simulation.tally import record_counts, record_run

__all__ = ["return_map", "steady_and_floquet", "FloquetResult", "floquet_map"]


def _check(params: ClimberParams) -> None:
    ok, why = applicable(params)
    if not ok:
        raise ParameterError(why)


def return_map(params: ClimberParams, z, corner: int, *, fallback: bool = True
               ) -> tuple[np.ndarray, int, float]:
    """P(z) in compiled code: (z_next, corner_next, dy), as :func:`dynaclimb.analysis.limitcycle.return_map`
    gives (landing.z, landing.corner, dy).

    Raises :class:`dynaclimb.analysis.limitcycle.MapError` where the map is undefined.  A leap the
    compiled engine does not model runs on the reference (``fallback``) or raises
    :class:`FastPathUnsupported`.
    """
    _check(params)
    z = np.asarray(z, dtype=float)
    z_next = np.empty(3)
    code, corner_next, dy, _t, reason = _rm.return_map_c(pack(params), z, int(corner), z_next)
    if code != _rm.MAP_UNSUPPORTED:
        record_run("compiled")
    if code == _rm.MAP_OK:
        return z_next, int(corner_next), float(dy)
    if code == _rm.MAP_UNSUPPORTED:
        if not fallback:
            raise FastPathUnsupported(f"return map from z={np.round(z, 6).tolist()}: "
                                      f"{MESSAGES[Reason(reason)]}")
        # the leap is handed to the reference, whose run the tally counts itself
        record_counts({"handovers": 1})
        land, dy = section.return_map(params, z, corner, engine="reference")
        return land.z, land.corner, dy
    raise MapError(f"no sticking landing on the other wall from z={np.round(z, 6).tolist()}: "
                   f"{_rm.MAP_CODES[code]}")


@dataclass(frozen=True)
class FloquetResult:
    """The symmetric period-1 fixed point near the steady state and its multipliers.

    ``z`` (theta, theta_dot, varphi in [0, 2 pi)), ``corner`` (landing corner), ``jacobian``
    DP (3 x 3), ``multipliers`` its eigenvalues, largest modulus first; ``dy_leap`` (m) is
    the fixed point's rise per leap.  ``ok`` is False (and ``message`` says why) where the
    map or the compiled engine failed; ``converged`` whether Newton reached ``tol``.
    ``transient`` is how the simulation from params.start ended ("completed", "fell", ...,
    loop.STATUS): a design that falls before its steady state can still have a fixed
    point, found from the run's last sticking landing as limitcycle.limit_cycle does.
    ``transient_residual`` is the scaled |P(z) - z| at that landing (how far the run was
    from repeating itself; NaN without a landing).
    """

    ok: bool
    converged: bool
    z: np.ndarray
    corner: int
    jacobian: np.ndarray
    multipliers: np.ndarray
    residual: float
    iterations: int
    dy_leap: float
    message: str = ""
    transient: str = "completed"
    transient_residual: float = math.nan

    @property
    def max_abs_multiplier(self) -> float:
        return float(np.max(np.abs(self.multipliers))) if self.ok else math.nan

    @property
    def stable(self) -> bool:
        return self.ok and self.converged and self.max_abs_multiplier < 1.0


def _result(z, J, info) -> FloquetResult:
    code = int(info[0]) if math.isfinite(info[0]) else _rm.MAP_NO_START
    ok = code == _rm.MAP_OK
    mult = np.linalg.eigvals(J) if ok else np.full(3, np.nan + 0j)
    mult = mult[np.argsort(-np.abs(mult))] if ok else mult
    msg = "" if ok else _rm.MAP_CODES[code]
    if code == _rm.MAP_UNSUPPORTED:
        msg += f": {MESSAGES[Reason(int(info[6]))]}"
    return FloquetResult(ok, bool(info[2] == 1.0), z.copy(), int(info[1]) if math.isfinite(info[1]) else -1,
                         J.copy(), mult, float(info[3]), int(info[4]) if math.isfinite(info[4]) else 0,
                         float(info[5]), msg, _transient(info[7]), float(info[8]))


def _transient(code) -> str:
    return STATUS[int(code)] if math.isfinite(code) else "unsupported"


def steady_and_floquet(params: ClimberParams, *, transient_leaps: int = 40, tol: float = 1e-10,
                       max_iter: int = 20, rel_step: float = 1e-6) -> FloquetResult:
    """Simulate ``transient_leaps`` leaps from params.start, take its last sticking landing,
    find the symmetric fixed point of P by damped Newton and its Floquet multipliers from a
    central finite-difference Jacobian -- limitcycle.limit_cycle's recipe, one compiled call."""
    _check(params)
    z, J, info = np.zeros(3), np.zeros((3, 3)), np.zeros(9)
    _rm.steady_floquet_c(pack(params), start_vector(params), int(transient_leaps), float(tol),
                         int(max_iter), float(rel_step), z, J, info)
    record_run("compiled")
    return _result(z, J, info)


def floquet_map(params: ClimberParams, A, omega, *, transient_leaps: int = 40, tol: float = 1e-10,
                max_iter: int = 20, rel_step: float = 1e-6) -> dict[str, np.ndarray]:
    """:func:`steady_and_floquet` over the grid A x omega (rad, rad/s), numba-parallel.

    Returns arrays of shape (len(A), len(omega)): "max_abs_multiplier", "converged", "ok",
    "dy_leap", "theta" (fixed point theta), "code" (0 ok, else an index into
    returnmap.MAP_CODES), "transient_completed" (the simulation from the start reached its
    transient_leaps without falling or another early end) and "multipliers" (..., 3).
    """
    _check(params)
    A, omega = np.atleast_1d(np.asarray(A, float)), np.atleast_1d(np.asarray(omega, float))
    designs = [dataclasses.replace(params, drive=dataclasses.replace(params.drive, A=a, omega=w))
               for a in A for w in omega]
    Ps = np.stack([pack(p) for p in designs])
    starts = np.stack([start_vector(p) for p in designs])
    n = len(designs)
    Z, Js, infos = np.zeros((n, 3)), np.zeros((n, 3, 3)), np.zeros((n, 9))
    _rm.steady_floquet_many(Ps, starts, int(transient_leaps), float(tol), int(max_iter),
                            float(rel_step), Z, Js, infos)
    record_counts({"runs": {"compiled": n}})
    code = np.where(np.isfinite(infos[:, 0]), infos[:, 0], _rm.MAP_NO_START).astype(int)
    ok = code == _rm.MAP_OK
    mult = np.full((n, 3), np.nan + 0j)
    if ok.any():
        ev = np.linalg.eigvals(Js[ok])
        order = np.argsort(-np.abs(ev), axis=1)
        mult[ok] = np.take_along_axis(ev, order, axis=1)
    shape = (len(A), len(omega))
    return {"max_abs_multiplier": np.abs(mult[:, 0]).reshape(shape),
            "converged": (infos[:, 2] == 1).reshape(shape),
            "ok": ok.reshape(shape), "dy_leap": infos[:, 5].reshape(shape), "theta": Z[:, 0].reshape(shape),
            "code": code.reshape(shape), "transient_completed": (infos[:, 7] == 0).reshape(shape),
            "multipliers": mult.reshape(shape + (3,))}


_ = FastPathUnsupported
