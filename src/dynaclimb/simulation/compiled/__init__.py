"""A compiled compiled engine for the paper's idealised robot (issue 4).

With a massless body (m_body = I_body = I_p = 0), no slip (mu = inf) and e = 0 the robot
is two point masses -- m_b at the hinge, m_p at the bob -- joined by a massless body, and:

* flight is closed form (:mod:`.flight`): a CoM parabola and a constant rate of
  psi = theta + phi; its gap guards are explicit functions of time, solved without misses;
* stance on a pinned corner is one ODE in theta (:mod:`.stance`), integrated by a compiled
  DOP853 (:mod:`.rk`) to tolerances.rtol / atol, events on its dense output;
* an impact is a 3 x 3 impulse problem (:mod:`.impact`).

The loop (:mod:`.engine`) is numba-compiled with an on-disk cache (``cache=True``): the first
process compiles (tens of seconds), later ones load the cache.  Note numba checks only
each function's own file for staleness: after editing one module of this package, delete
``src/dynaclimb/simulation/compiled/__pycache__`` (or set NUMBA_CACHE_DIR) so its callers recompile.

Public API: :func:`applicable`, :func:`simulate` (a Trajectory like the reference's),
:func:`stream` (O(1)-memory running summaries), :func:`return_map` and
:func:`steady_and_floquet` (the limit-cycle section of :mod:`dynaclimb.analysis.limitcycle`).
``dynaclimb.simulate(..., engine="auto")`` uses this path whenever it applies.
"""

from dynaclimb.simulation.compiled.api import FastPathUnsupported, Stat, StreamSummary, simulate, stream
from dynaclimb.simulation.compiled.cycles import FloquetResult, floquet_map, return_map, steady_and_floquet
from dynaclimb.simulation.compiled.layout import applicable

__all__ = ["applicable", "simulate", "stream", "StreamSummary", "Stat", "FastPathUnsupported",
           "return_map", "steady_and_floquet", "FloquetResult", "floquet_map"]
