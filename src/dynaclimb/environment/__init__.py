"""Environments beyond the paper's two parallel planes: polyline walls, pegs, courses.

=================  ==============================================================
module             what it holds
=================  ==============================================================
:mod:`.spec`       :class:`Environment`, the validated ``[environment]`` section
:mod:`.generators` width profiles, steps, tapers, tilted channels, random pegs
:mod:`.courses`    seeded courses (kinds x tiers) for benchmarks and controllers
:mod:`.expand`     the ``generator = {kind = ...}`` table of ``[environment]``
=================  ==============================================================

``docs/environments.md`` describes the section, the generators and the courses.

The geometry the engines query (signed distances, contact features, O(log n) lookup)
is :mod:`dynaclimb.model.geometry`.
"""

from dynaclimb.environment.spec import Environment, MAX_PEGS, MAX_VERTICES

__all__ = ["Environment", "MAX_PEGS", "MAX_VERTICES"]
