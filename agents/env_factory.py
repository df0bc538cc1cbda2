"""The tuning environment of a training config: its constructor arguments, a LimiterTuningEnv, its twins, its
context set, its action space and Table 1's action in that space.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np


def env_kwargs(cfg: Mapping[str, Any]) -> dict[str, Any]:
    """Constructor arguments of LimiterTuningEnv from a config's ``env`` section (None entries left out)."""
    return {k: v for k, v in cfg["env"].items() if v is not None}


def make_env(cfg: Mapping[str, Any]):
    """A LimiterTuningEnv for the config (not seeded: call reset(seed=...))."""
    from admitgym.envs.limiter_tuning import LimiterTuningEnv

    return LimiterTuningEnv(**env_kwargs(cfg))


def env_twins(cfg: Mapping[str, Any]) -> int:
    """How many twins the config's environment draws its episodes' unknowns from."""
    env = make_env(cfg)
    n = env.n_twins
    env.close()
    return n


def context_sampler(cfg: Mapping[str, Any]):
    """The ContextSet the config's environment draws from (for tuners that pin contexts themselves)."""
    from admitgym.envs.context import apply_calibration, context_set, load_env_config

    env = cfg["env"]
    data = load_env_config(env["config"])
    if env["scenarios"] is not None:
        data = {**data, "scenarios": list(env["scenarios"])}
    return apply_calibration(context_set(data, env["context_set"]), env.get("calibration"))


def space_of(cfg: Mapping[str, Any]) -> str:
    """The action space a config's environment uses: ``env.action_space`` (None: the environment's ``box``)."""
    return cfg["env"].get("action_space") or "box"


def table1_action(space: str = "box") -> np.ndarray:
    """The action of the paper's Table 1 parameters: exact and interior in ``wide``; in ``box`` J sits just
    inside the lower edge (clipped to the box)."""
    from admitgym.control.params import LimiterParams
    from admitgym.envs.space import action_map

    return np.clip(action_map(space).to_action(LimiterParams.paper()), -1.0, 1.0)
