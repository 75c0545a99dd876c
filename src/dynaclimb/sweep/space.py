"""Design spaces: which parameter values a sweep evaluates.

A sweep varies flat parameter names (``A``, ``omega``, ``l_p``, ... as in
``dynaclimb params --list``) over either

* a **grid**, the Cartesian product of one list of values per name (``--grid
  NAME=START:STOP:COUNT`` or ``--grid NAME=v1,v2,...``), the last name varying fastest; or
* **samples**, N points in a box (``--bounds NAME=LO:HI``) drawn by Latin-hypercube
  (``lhs``, scipy.stats.qmc) or plain uniform random (``random``) sampling from a seed.

Either way the designs are numbered 0 .. N-1 and :attr:`DesignSpace.table` holds the
parameter values of each (N x k).  The numbering depends only on the space, so a
resumed or re-chunked sweep evaluates the same design under the same number.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from dynaclimb.params import ParameterError, describe_fields, field_names

__all__ = ["DesignSpace", "parse_axis", "parse_bounds", "grid", "samples", "unit_of"]

METHODS = ("lhs", "random")


def unit_of(name: str) -> str:
    """The SI unit of a flat parameter name."""
    for _, key, unit, _, _ in describe_fields():
        if key == name:
            return unit
    raise ParameterError(f"unknown parameter {name!r}; allowed: {', '.join(field_names())}")


def _check_name(name: str, flag: str, spec: str) -> str:
    name = name.strip()
    if name not in field_names():
        raise ParameterError(f"{flag} {spec!r}: unknown parameter {name!r}; allowed: "
                             f"{', '.join(field_names())}")
    return name


def parse_axis(spec: str, flag: str = "--grid") -> tuple[str, list[float]]:
    """Parse ``NAME=START:STOP:COUNT`` or ``NAME=v1,v2,...`` into (name, values)."""
    if "=" not in spec:
        raise ParameterError(f"{flag} {spec!r} is malformed; expected NAME=START:STOP:COUNT or "
                             "NAME=v1,v2,...")
    name, _, text = spec.partition("=")
    name = _check_name(name, flag, spec)
    try:
        if ":" in text:
            start, stop, count = text.split(":")
            n = int(count)
            if n < 1:
                raise ValueError
            values = list(np.linspace(float(start), float(stop), n))
        else:
            values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ParameterError(f"{flag} {spec!r} is malformed; expected NAME=START:STOP:COUNT "
                             "(COUNT >= 1) or NAME=v1,v2,...") from None
    if not values:
        raise ParameterError(f"{flag} {spec!r} has no values")
    if not all(np.isfinite(values)):
        raise ParameterError(f"{flag} {spec!r}: values must be finite numbers")
    return name, [float(v) for v in values]


def parse_bounds(spec: str, flag: str = "--bounds") -> tuple[str, float, float]:
    """Parse ``NAME=LO:HI`` (LO < HI, both finite)."""
    if "=" not in spec or spec.count(":") != 1:
        raise ParameterError(f"{flag} {spec!r} is malformed; expected NAME=LO:HI")
    name, _, text = spec.partition("=")
    name = _check_name(name, flag, spec)
    try:
        lo, hi = (float(v) for v in text.split(":"))
    except ValueError:
        raise ParameterError(f"{flag} {spec!r} is malformed; expected NAME=LO:HI") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ParameterError(f"{flag} {spec!r}: need finite LO < HI")
    return name, lo, hi


@dataclass(frozen=True)
class DesignSpace:
    """The designs of a sweep (see the module docstring).

    Attributes
    ----------
    kind : "grid" or "samples"
    names : the varied flat parameter names
    axes : for a grid, the values of each name (else empty)
    bounds : for samples, (lo, hi) of each name (else empty)
    method, seed : the sampling method and its seed (samples only)
    table : (N, k) array, the parameter values of design i in row i
    """

    kind: str
    names: tuple[str, ...]
    axes: tuple[tuple[float, ...], ...]
    bounds: tuple[tuple[float, float], ...]
    method: str
    seed: int
    table: np.ndarray

    @property
    def size(self) -> int:
        return int(self.table.shape[0])

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(unit_of(n) for n in self.names)

    @property
    def shape(self) -> tuple[int, ...]:
        """Grid shape (one length per name), or (N,) for samples."""
        return tuple(len(a) for a in self.axes) if self.kind == "grid" else (self.size,)

    def overrides(self, i: int) -> list[str]:
        """Design ``i`` as ``--set`` items."""
        return [f"{n}={float(v)!r}" for n, v in zip(self.names, self.table[i])]

    def spec(self) -> dict:
        """A JSON-able description that identifies the space (for resuming)."""
        return {"kind": self.kind, "names": list(self.names),
                "axes": [list(a) for a in self.axes], "bounds": [list(b) for b in self.bounds],
                "method": self.method, "seed": self.seed, "size": self.size}

    def spec_json(self) -> str:
        return json.dumps(self.spec(), sort_keys=True)


def grid(axes: list[tuple[str, list[float]]]) -> DesignSpace:
    """The Cartesian product of ``(name, values)`` axes, the last varying fastest."""
    if not axes:
        raise ParameterError("--grid: give at least one NAME=START:STOP:COUNT")
    names = [n for n, _ in axes]
    if len(set(names)) != len(names):
        raise ParameterError(f"--grid: a parameter appears twice ({', '.join(names)})")
    mesh = np.meshgrid(*[np.asarray(v, float) for _, v in axes], indexing="ij")
    table = np.stack([m.ravel() for m in mesh], axis=1)
    return DesignSpace("grid", tuple(names), tuple(tuple(map(float, v)) for _, v in axes), (),
                       "", 0, table)


def samples(bounds: list[tuple[str, float, float]], n: int, method: str = "lhs",
            seed: int = 0) -> DesignSpace:
    """``n`` designs in the box ``bounds`` by Latin hypercube or uniform random sampling."""
    from scipy.stats import qmc

    if not bounds:
        raise ParameterError("--samples: give --bounds NAME=LO:HI for at least one parameter")
    if method not in METHODS:
        raise ParameterError(f"--method {method!r} is unknown; allowed: {', '.join(METHODS)}")
    if n < 1:
        raise ParameterError(f"--samples {n} is out of range; allowed: >= 1")
    names = [b[0] for b in bounds]
    if len(set(names)) != len(names):
        raise ParameterError(f"--bounds: a parameter appears twice ({', '.join(names)})")
    k = len(bounds)
    rng = np.random.default_rng(seed)
    unit = qmc.LatinHypercube(d=k, rng=rng).random(n) if method == "lhs" else rng.random((n, k))
    lo = np.array([b[1] for b in bounds])
    hi = np.array([b[2] for b in bounds])
    return DesignSpace("samples", tuple(names), (), tuple((float(a), float(b)) for _, a, b in bounds),
                       method, int(seed), lo + unit * (hi - lo))
