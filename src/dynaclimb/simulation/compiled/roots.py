"""The safeguarded Newton iteration shared by the closed-form modes (flight, two-point stance).

Their guards are explicit functions of time with explicit rates. Once a safe march has
bracketed a guard's downward zero in [lo, hi] (value > 0 at lo, <= 0 at hi), the zero is
refined to ~1e-16 s. Each mode's ``_refine`` starts at x = hi, evaluates its own guard at
x and hands the value and rate to :func:`newton_step`, which holds the iteration's logic,
until it says done or MAX_NEWTON steps have run; the root is the last x.

The guard is not passed in as a function: numba compiles a dispatcher passed as a value
with its address in the code, and its callers (the engine among them) could no longer be
cached on disk.
"""

from __future__ import annotations

from dynaclimb.simulation.compiled.jit import kernel

__all__ = ["MAX_NEWTON", "newton_step"]

MAX_NEWTON = 200


@kernel
def newton_step(x, f, fd, lo, hi):
    """One safeguarded Newton step for a root in [lo, hi] (guard > 0 at lo, <= 0 at hi).

    ``f`` and ``fd`` are the guard's value and rate at the iterate ``x``. Returns
    (done, x, lo, hi): done with ``x`` the root, or not done with ``x`` the next iterate
    (Newton, or bisection where Newton leaves the bracket) and the narrowed bracket.
    """
    if f == 0.0:
        return True, x, lo, hi
    if f > 0.0:
        lo = x
    else:
        hi = x
    if hi - lo <= 4e-16 * max(1.0, abs(hi)):
        return True, (hi if f <= 0.0 else x), lo, hi
    xn = x - f / fd if fd != 0.0 else 0.5 * (lo + hi)
    if not (lo < xn < hi):
        xn = 0.5 * (lo + hi)
    if abs(xn - x) <= 2e-16 * max(1.0, abs(x)):
        return True, xn, lo, hi
    return False, xn, lo, hi
