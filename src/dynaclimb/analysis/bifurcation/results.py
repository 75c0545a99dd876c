"""What continuation finds: branches, located bifurcations, their summaries."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from dynaclimb.analysis.bifurcation.family import (
    _xarray,
)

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
    the last value); ``parent`` is the index of the branch it doubled from; ``engine`` the
    engine its return maps were asked for ("auto", "compiled" or "reference").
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
    engine: str = "auto"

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
                attrs={"period": br.period, "end": br.end, "units": self.unit,
                       "engine": br.engine})
        return out


def feigenbaum_ratios(values: Sequence[float]) -> np.ndarray:
    """delta_k = (p_k - p_{k-1}) / (p_{k+1} - p_k) for successive doubling values p_k
    (Feigenbaum's delta = 4.669... for a smooth unimodal cascade)."""
    p = np.asarray(values, dtype=float)
    if p.size < 3:
        return np.zeros(0)
    return (p[1:-1] - p[:-2]) / (p[2:] - p[1:-1])



# -- summaries --------------------------------------------------------------------------

def leading_multiplier(mult: np.ndarray) -> float:
    """sign(Re lambda) |lambda| of the multiplier of largest modulus: continuous where a
    complex pair meets the real axis, and it passes -1 at a period doubling, +1 at a
    fold, and reaches |1| at a Neimark-Sacker point."""
    mult = np.asarray(mult)
    m = mult[int(np.argmax(np.abs(mult)))]
    return float(math.copysign(abs(m), m.real))
