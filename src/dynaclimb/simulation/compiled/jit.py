"""The numba decorators of the compiled engine's kernels: ``@kernel`` is ``njit`` with a disk
cache and numpy's error model, ``@inlined_kernel`` the same inlined into its callers.

Under numba's default (python) error model every float division checks its divisor and
can raise ZeroDivisionError, so each kernel that divides (the stance's theta_ddot, the
step-size control, ...) carries a test, a branch and an exception exit per division, which
also keep LLVM from inlining the small kernels into their callers.  With numpy's model a
division is the plain IEEE one: the same result wherever the python model does not raise
(the engine's runs are bit-for-bit the same, 6-8 % faster per leap); a division by zero
gives inf or nan instead of an exception, which the engine's finite checks and step
control already treat (a degenerate mode's inf/nan, as slide.slide_eval documents).
"""

from __future__ import annotations

from numba import njit

__all__ = ["kernel", "inlined_kernel", "nrt_free_kernel", "parallel_kernel"]

_KERNEL = njit(cache=True, error_model="numpy")
_INLINED = njit(cache=True, error_model="numpy", inline="always")
_NRT_FREE = njit(cache=True, error_model="numpy", _nrt=False)
_PARALLEL = njit(cache=True, parallel=True, error_model="numpy")


def kernel(fn):
    """Compile ``fn`` with numba, cached to disk, under numpy's error model."""
    return _KERNEL(fn)


def inlined_kernel(fn):
    """:func:`kernel`, inlined by numba into each caller's own IR.

    A kernel that calls another compiled function (one LLVM does not inline) increfs and
    decrefs each of its array arguments on entry and exit; one whose calls are all inlined
    has them all pruned, and that is what these are for (the integrator's stage kernels,
    integrate.py).  Inlined into a kernel that still calls others they do not help: their
    arguments get the same pairs at each call site.
    """
    return _INLINED(fn)


def nrt_free_kernel(fn):
    """:func:`kernel` compiled without numba's reference counting (its ``_nrt=False``).

    Numba counts the references of every array bound to a variable, an inlined kernel's
    arguments included, with an atomic increment and decrement each; its pruning pass
    removes the pairs of straight code but not those around branches.  The servo's
    right-hand side inlines a dozen kernels with branches (the contact, the joint's
    direction, the feed-forward, the inductance), and its stages spent more time in
    those atomic operations than in the arithmetic (perf: 60 % of a servo run).  A
    kernel compiled so may take arrays and call inlined kernels, but must not allocate
    an array nor call a kernel that returns one.
    """
    return _NRT_FREE(fn)


def parallel_kernel(fn):
    """:func:`kernel` with numba's parallel loops (``prange``)."""
    return _PARALLEL(fn)
