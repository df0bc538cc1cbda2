"""The Gymnasium tuning environment: ``gymnasium.make("admitgym/LimiterTuning-v0")`` after ``import admitgym``."""

from admitgym.envs.action import ActionMap
from admitgym.envs.context import Context, ContextSet, context_set, load_env_config
from admitgym.envs.registration import ENV_ID, register_envs
from admitgym.envs.scoring import RewardWeights, reward_terms, rollout_metrics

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
