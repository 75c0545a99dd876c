"""The compiled engine in an environment: polyline walls, pegs, gravity in any direction.

A port of the reference's scene path (:mod:`dynaclimb.model.scene`,
:mod:`dynaclimb.model.scene_modes`, :mod:`dynaclimb.simulation.reference`) onto numba
kernels: the environment packed into arrays (:mod:`.pack`), distances and contact pairs
(:mod:`.geometry`; the pendulum's, where ``environment.pendulum_collides`` is true,
:mod:`.pendulum`; both through :mod:`.pairs`), mode dynamics and contact problems
(:mod:`.dynamics`), a mode's DOP853 integration with its guards and dip scan
(:mod:`.segment`), and the event loop (:mod:`.loop`) that applies the reference's resets.
:func:`simulate` returns a Trajectory laid out as the reference's.
"""

from dynaclimb.simulation.compiled.scene.api import Unsupported, simulate

__all__ = ["simulate", "Unsupported"]
