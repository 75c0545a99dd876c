"""Bifurcations of the climbing gait as one parameter varies: brute force and continuation.

Two independent views of the same question, "what does the steady gait do as parameter
``name`` goes through ``values``?":

* :func:`brute_force` simulates every value from the default start (released from rest),
  throws away a transient and records the steady Poincaré values: the mirror-normalised
  body angle at each leap's landing impact, the height gained per leap, the landing
  corner, and the gait label of :func:`dynaclimb.analysis.metrics.summarize`.  A period-n gait
  shows n distinct landing angles, an irregular (chaotic or quasi-periodic) one a cloud.
  Only attractors are seen.  Failed runs (falling, jamming, an exception) are recorded
  with their status; nothing raises.
* :func:`continue_period1` follows the symmetric period-1 fixed point of the leap-to-leap
  return map P (:func:`dynaclimb.analysis.limitcycle.return_map`) by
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
a border (:class:`~dynaclimb.analysis.limitcycle.BorderError`), and a located point whose two
sides differ in contact sequence, or whose critical multiplier jumps, is flagged
``smooth=False`` (a border-collision bifurcation).  The return map ends a leap at the
first *sticking* impact on the other wall, so orbits with bouncing landings stay inside
the 3-D section.  docs/period-doubling.md reports what this finds.

The multipliers are those of P^n, one per n leaps, as in :class:`limitcycle.LimitCycle`.

Every public function (:func:`brute_force`, :func:`continue_period1`,
:func:`continue_branch`, :func:`locate`, :func:`orbit_events`) takes ``engine`` ("auto",
"compiled" or "reference", :func:`dynaclimb.simulation.simulate`) and runs every one of its
simulations on it; the results record it (``to_xarray()`` attrs).

Results are plain dataclasses of numpy arrays; ``to_xarray()`` converts them to xarray
(imported lazily, so the module loads fast).  :func:`dynaclimb.plot.bifurcation.plot_bifurcation`
draws them; this module never imports matplotlib.
"""

from __future__ import annotations

from dynaclimb.analysis.bifurcation.brute import BruteForceResult, brute_force, landings
from dynaclimb.analysis.bifurcation.continuation import continue_branch, continue_period1, locate
from dynaclimb.analysis.bifurcation.family import (
    BorderError, ParameterPath, apply, interpolate, parameter_unit)
from dynaclimb.analysis.bifurcation.orbits import orbit_events
from dynaclimb.analysis.bifurcation.results import (
    Bifurcation,
    Branch,
    ContinuationResult,
    _fmt_complex,  # noqa: F401  (the tests format multipliers with it)
    feigenbaum_ratios,
    leading_multiplier,
)

__all__ = ["ParameterPath", "interpolate", "apply", "parameter_unit",
           "BruteForceResult", "brute_force", "landings", "BorderError",
           "Branch", "Bifurcation", "ContinuationResult", "continue_period1", "continue_branch",
           "locate", "orbit_events", "feigenbaum_ratios", "leading_multiplier"]
