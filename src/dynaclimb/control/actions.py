"""The bounds of a controller's action: the drive's next segment (A, omega, offset).

The Gymnasium environment's action box and the built-in controllers' clip share them.  They
span the paper's drives (paper-sim: 0.5 rad at 70 rad/s; paper-experiment: 0.3 rad at
25 rad/s) with room on both sides.
"""

from __future__ import annotations

import numpy as np

__all__ = ["ACTION_LOW", "ACTION_HIGH"]

ACTION_LOW = np.array([0.1, 20.0, -0.3])
"""Lowest (A rad, omega rad/s, offset rad) of an action."""
ACTION_HIGH = np.array([0.8, 110.0, 0.3])
"""Highest (A rad, omega rad/s, offset rad) of an action."""
