"""The ``generator`` table of ``[environment]``: a generator's kind and arguments, expanded
into the environment's walls and pegs when the parameters are read.

``generator = {kind = "taper", d0 = 0.08, angle = 0.02}`` calls
:func:`dynaclimb.environment.generators.taper` with those keyword arguments.  The kinds:

===============  =================================================================
kind             the function, and its keyword names
===============  =================================================================
``parallel``     :func:`~.generators.parallel`: d, name
``profile``      :func:`~.generators.profile`: points, centre, name
``taper``        :func:`~.generators.taper`: d0, angle, y0, length, name
``steps``        :func:`~.generators.steps`: d, rise, step, n, y0, side, name
``tilted``       :func:`~.generators.tilted`: d, alpha, name
``random_pegs``  :func:`~.generators.random_pegs`: env, seed, n, r, y_range, x_margin,
                 min_gap, band, name
``mirror``       :func:`~.generators.mirror`: env, name
``rotate``       :func:`~.generators.rotate`: env, angle, name
``course``       :func:`~.courses.course`: course (the course's kind), tier, seed,
                 length, d
===============  =================================================================

``env`` is itself a generator table (``{kind = "random_pegs", env = {kind = "parallel",
d = 0.08}, seed = 1, ...}``).  A parameter file keeps the expanded walls, never the
generator: :meth:`~dynaclimb.params.ClimberParams.to_dict` writes the polylines.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

from dynaclimb.environment import courses, generators
from dynaclimb.environment.spec import Environment
from dynaclimb.errors import ParameterError

__all__ = ["GENERATORS", "expand"]


def _course(course: str, tier: str, seed: int, length: float = 1.0,
            d: float = courses.PAPER_SIM_D) -> Environment:
    """:func:`~.courses.course` under the key ``course`` for the course's kind (``kind``
    names the generator)."""
    return courses.course(course, tier, seed, length, d=d)


GENERATORS: dict[str, Callable[..., Environment]] = {
    "parallel": generators.parallel, "profile": generators.profile, "taper": generators.taper,
    "steps": generators.steps, "tilted": generators.tilted,
    "random_pegs": generators.random_pegs, "mirror": generators.mirror,
    "rotate": generators.rotate, "course": _course,
}
"""Generator kind -> the function its table's other keys are the keyword arguments of."""


def _suggest(name: str, known: list[str]) -> str:
    import difflib

    close = difflib.get_close_matches(str(name), known, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def expand(table: Any, where: str = "generator") -> Environment:
    """The environment of generator ``table`` (see the module docstring); ``where`` names
    the table in the one-line :class:`~dynaclimb.params.ParameterError` of a fault, e.g.
    ``environment.generator``."""
    if not isinstance(table, dict):
        raise ParameterError(f"{where} = {table!r} is not a table; allowed: {{kind = \"...\", "
                             f"...}} with kind one of {', '.join(GENERATORS)}")
    kind = table.get("kind")
    if kind not in GENERATORS:
        shown = "missing" if kind is None else f"{kind!r} is not known"
        raise ParameterError(f"{where}.kind {shown}{_suggest(str(kind), list(GENERATORS))}; "
                             f"allowed: {', '.join(GENERATORS)}")
    fn = GENERATORS[kind]
    params = inspect.signature(fn).parameters
    names = list(params)
    kwargs: dict[str, Any] = {}
    for key, value in table.items():
        if key == "kind":
            continue
        if key not in params:
            raise ParameterError(f"unknown key {where}.{key}{_suggest(key, names)}; allowed "
                                 f"for kind = {kind!r}: {', '.join(names)}")
        kwargs[key] = expand(value, f"{where}.{key}") if key == "env" else value
    missing = [n for n, p in params.items() if p.default is p.empty and n not in kwargs]
    if missing:
        raise ParameterError(f"{where}: kind = {kind!r} needs {', '.join(missing)}; allowed: "
                             f"{', '.join(names)}")
    try:
        return fn(**kwargs)
    except ParameterError as exc:
        raise ParameterError(f"{where}: {exc}") from None
