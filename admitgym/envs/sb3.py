"""stable-baselines3's ``VecEnv`` over the native vector environment (:mod:`admitgym.envs.vector`).

``SB3VecEnv(num_envs=N, **env_kwargs)`` (or ``SB3VecEnv(venv)``) runs the N episodes of each ``step`` in
lockstep on the batched twin. SB3 resets a sub-environment in the step that ends its episode, as the vector
environment does: ``step_wait`` returns the next episodes' observations, ``dones`` all True (every episode is
one step), and ``infos[i]``, the ended episode's info (every reward term, the metrics, the reference, the context,
the parameters) with ``terminal_observation`` and ``TimeLimit.truncated``. Imports stable-baselines3: import this
module only where it is installed.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from admitgym.envs.vector import LimiterTuningVectorEnv, unbatch_info

__all__ = ["SB3VecEnv", "unbatch_info"]


class SB3VecEnv(VecEnv):
    """A :class:`~admitgym.envs.vector.LimiterTuningVectorEnv` as stable-baselines3's ``VecEnv``."""

    def __init__(self, venv: LimiterTuningVectorEnv | None = None, **kwargs: Any) -> None:
        self.venv = venv if venv is not None else LimiterTuningVectorEnv(**kwargs)
        super().__init__(self.venv.num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions = np.zeros(self.venv.action_space.shape, dtype=np.float32)

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        options = [o or None for o in self._options]  # set_options: one dict per sub-environment
        obs, infos = self.venv.reset(seed=seeds, options=None if all(o is None for o in options) else options)
        self.reset_infos = [unbatch_info(infos, i) for i in range(self.num_envs)]
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.venv.action_space.shape)

    def step_wait(self):
        obs, rewards, terminated, truncated, infos = self.venv.step(self._actions)
        dones = terminated | truncated
        out = []
        for i in range(self.num_envs):
            info = unbatch_info(infos.get("final_info", {}), i) if dones[i] else {}
            if dones[i]:
                info["terminal_observation"] = infos["final_obs"][i]
            info["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            out.append(info)
        self.reset_infos = [
            unbatch_info({k: v for k, v in infos.items() if "final" not in k}, i) for i in range(self.num_envs)
        ]
        return obs, rewards.astype(np.float32), dones, out

    def close(self) -> None:
        self.venv.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self.venv.envs[i], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        for i in self._get_indices(indices):
            setattr(self.venv.envs[i], attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        envs = [self.venv.envs[i] for i in self._get_indices(indices)]
        return [getattr(e, method_name)(*method_args, **method_kwargs) for e in envs]

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [isinstance(self.venv.envs[i], wrapper_class) for i in self._get_indices(indices)]
