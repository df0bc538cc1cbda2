"""Registers the environments with Gymnasium (``import admitgym.envs`` calls :func:`register_envs`)."""

from __future__ import annotations

import gymnasium as gym

ENV_ID = "admitgym/LimiterTuning-v0"


def register_envs() -> None:
    """Register ``admitgym/LimiterTuning-v0`` (idempotent; the entry point is imported lazily)."""
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="admitgym.envs.limiter_tuning:LimiterTuningEnv", max_episode_steps=1)
