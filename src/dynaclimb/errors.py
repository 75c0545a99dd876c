"""The error every validation raises, and the number test behind the checks.

Both live here, below :mod:`dynaclimb.params` and :mod:`dynaclimb.environment`, so that the
environment's modules (which :mod:`dynaclimb.params` imports) can raise the same
:class:`ParameterError` without importing :mod:`dynaclimb.params` back.  Import them from
:mod:`dynaclimb.params` as before: it re-exports both.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

__all__ = ["ParameterError", "real_number"]


class ParameterError(ValueError):
    """A parameter value outside its allowed range, or an unknown name."""


ParameterError.__module__ = "dynaclimb.params"  # where users import it from, and its repr


def real_number(value: Any) -> float | None:
    """``value`` as a float if it is a real number (Python or numpy, or a 0-d array of
    one), else None.  Booleans are not numbers here: ``True`` for a length is a mistake."""
    if type(value) is float or type(value) is int:  # the common case, without the ABC checks
        return float(value)
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        return None
    return float(value)
