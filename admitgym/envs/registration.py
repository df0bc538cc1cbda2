"""Registers the environments with Gymnasium (``import admitgym.envs`` calls :func:`register_envs`)."""

from __future__ import annotations

import gymnasium as gym

ENV_ID = "admitgym/LimiterTuning-v0"


def register_envs() -> None:
    """Register ``admitgym/LimiterTuning-v0`` (idempotent; the entry points are imported lazily).

    ``gymnasium.make`` builds one :class:`~admitgym.envs.limiter_tuning.LimiterTuningEnv`;
    ``gymnasium.make_vec(ENV_ID, num_envs=N, vectorization_mode="vector_entry_point")`` the native
    :class:`~admitgym.envs.vector.LimiterTuningVectorEnv` (N episodes per step in lockstep on the batched twin),
    and ``vectorization_mode="sync"`` or ``"async"`` Gymnasium's wrappers of N single environments.
    """
    if ENV_ID not in gym.registry:
        gym.register(
            id=ENV_ID,
            entry_point="admitgym.envs.limiter_tuning:LimiterTuningEnv",
            vector_entry_point="admitgym.envs.vector:make_vector_env",
            max_episode_steps=1,
        )
