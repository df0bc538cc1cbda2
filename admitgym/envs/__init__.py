"""The Gymnasium tuning environment: ``gymnasium.make("admitgym/LimiterTuning-v0")`` after ``import admitgym.envs``.

Importing this package registers the environment (Gymnasium 1.x has no plugin entry points, so registration
is the import). ``gymnasium.make("admitgym.envs:admitgym/LimiterTuning-v0")`` imports it and makes the
environment in one call; ``gymnasium.register_envs(admitgym.envs)`` states the dependency for linters.
"""

from admitgym.envs.action import ActionMap
from admitgym.envs.context import Context, ContextSet, context_set, load_env_config
from admitgym.envs.registration import ENV_ID, register_envs
from admitgym.envs.scoring import RewardWeights, reward_terms, rollout_metrics

register_envs()

__all__ = [
    "ENV_ID",
    "ActionMap",
    "Context",
    "ContextSet",
    "RewardWeights",
    "context_set",
    "load_env_config",
    "register_envs",
    "reward_terms",
    "rollout_metrics",
]
