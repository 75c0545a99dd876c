"""The engine switch of :func:`dynaclimb.hybrid.simulate` (its ``engine`` keyword).

``hybrid.simulate`` calls :func:`dispatch` first; dispatch either runs the fast path or
calls ``hybrid.simulate`` back with a thread-local flag set, so that the general body
runs, and stamps ``stats["engine"]`` on the result either way.
"""

from __future__ import annotations

import threading

from ..params import ParameterError

__all__ = ["dispatch", "in_general_body", "ENGINES"]

ENGINES = ("auto", "general", "fast")
_local = threading.local()


def in_general_body() -> bool:
    """True while :func:`dispatch` has asked hybrid.simulate to run its general body."""
    return getattr(_local, "general", False)


def _general(simulate, params, leaps, t_end, record, reason=None):
    _local.general = True
    try:
        traj = simulate(params, leaps=leaps, t_end=t_end, record=record)
    finally:
        _local.general = False
    traj.stats["engine"] = "general"
    if reason:
        traj.stats["fallback_reason"] = reason
    return traj


def dispatch(simulate, params, *, leaps, t_end, record, engine):
    """Run ``params`` on the engine asked for (see hybrid.simulate's ``engine``)."""
    if engine not in ENGINES:
        raise ParameterError(f"engine = {engine!r} is not known; allowed: {', '.join(ENGINES)}")
    if engine == "general":
        return _general(simulate, params, leaps, t_end, record)
    from . import api
    from .layout import applicable

    ok, why = applicable(params)
    if not ok:
        if engine == "fast":
            raise ParameterError(why)
        return _general(simulate, params, leaps, t_end, record, why)
    try:
        return api.simulate(params, leaps=leaps, t_end=t_end, record=record, fallback=False)
    except api.FastPathUnsupported as exc:
        if engine == "fast":
            raise
        from . import handover

        reason = str(exc)

        def general(p, *, leaps, t_end, record):
            return _general(simulate, p, leaps, t_end, record, reason)

        # the general path only over the leaps the fast path does not model
        return handover.simulate(params, leaps=leaps, t_end=t_end, record=record,
                                 general=general, first_error=reason, first_t=exc.t,
                                 first_partial=exc.partial)
