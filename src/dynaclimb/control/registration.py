"""The Gymnasium ids of dynaclimb's environments, registered when dynaclimb is imported.

Registration names the entry point as a string, so that it imports nothing but Gymnasium's
registry: the environment's module (and the compiled engine behind it) loads on the first
``gymnasium.make``.
"""

from __future__ import annotations

from dynaclimb.environment.courses import KINDS

__all__ = ["register_envs", "ENV_IDS"]

ENV_IDS = {"dynaclimb/Climb-v0": None, **{f"dynaclimb/Climb{k.capitalize()}-v0": k for k in KINDS}}
"""Each id and its course kind (None: the parallel planes)."""


def register_envs() -> None:
    """Register every id of :data:`ENV_IDS` with Gymnasium (each once)."""
    from gymnasium.envs.registration import register, registry

    for env_id, kind in ENV_IDS.items():
        if env_id not in registry:
            register(id=env_id, entry_point="dynaclimb.control.gym_env:ClimbEnv", kwargs={"kind": kind})
