"""The black-box tuners' episodes (random search, CMA-ES): ``n_envs`` at a time within the budget, each
recorded in the run's history.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.env_factory import env_kwargs, make_env
from agents.history import HistoryWriter, history_row
from agents.train_config import DEFAULTS


class EpisodeRunner:
    """Runs episodes for the black-box tuners, ``n_envs`` at a time, and records each in the history.

    Budget: ``simulated`` counts every scenario rollout, the tuner's episodes and the Table 1 references the
    environments' caches had to run (their ``simulated_episodes`` counters); ``left`` is ``budget`` minus
    that, and a batch runs only as many episodes as fit even if each needs its reference (2 rollouts; a
    vector step runs every environment, padding included, and the padding is counted), so ``simulated``
    never exceeds ``budget``.

    ``vector: native`` (the config's key): one :class:`~admitgym.envs.vector.LimiterTuningVectorEnv` of
    ``n_envs`` sub-environments in this process, each step's episodes in lockstep on the batched twin (one
    Table 1 cache for all); its reset is seeded with ``seed`` (sub-environment i with ``seed + i``) and every
    step auto-resets, pinned contexts are a per-sub-environment reset. ``vector: subproc``: with ``n_envs``
    1 the environment runs in this process: its first reset is seeded with ``seed`` and later ones continue
    its generator (pinned contexts do not consume draws); with more, a ``SubprocVecEnv`` like the RL runs'
    (environment i seeded with ``seed + i``, auto-reset after each one-step episode). Either way a seed fixes
    the sequence of contexts, and it is the same sequence PPO/SAC see with the same ``n_envs``, and the same
    episodes give the same metrics. A batch smaller than ``n_envs`` (only at an odd end of the budget) pads
    the step with copies whose episodes are discarded (on the last pinned context, if pinned).
    """

    def __init__(self, cfg: Mapping[str, Any], out: Path, seed: int, budget: int, progress: bool = True) -> None:
        self.n_envs = int(cfg.get("n_envs", 1))
        self.seed = int(seed)
        self.budget = int(budget)
        self.episode = 0
        self.simulated = 0
        self.env = self.venv = self.native = None
        if cfg.get("vector", DEFAULTS["vector"]) == "native":
            from admitgym.envs.vector import LimiterTuningVectorEnv

            self.native = LimiterTuningVectorEnv(num_envs=self.n_envs, **env_kwargs(cfg))
            self.native.reset(seed=self.seed)
        elif self.n_envs > 1:
            import functools

            from stable_baselines3.common.vec_env import SubprocVecEnv

            self.venv = SubprocVecEnv([functools.partial(make_env, dict(cfg)) for _ in range(self.n_envs)])
            self.venv.seed(self.seed)
            self.venv.reset()
        else:
            self.env = make_env(cfg)
            self.env.reset(seed=self.seed)  # draws the first context, as a vector env's first reset does
        self._fresh = True
        self._counted = 0  # the environments' simulated_episodes, summed, at the last count
        self.history = HistoryWriter(Path(out) / "history.csv")
        self._bar = None
        if progress:
            from tqdm import tqdm

            self._bar = tqdm(total=self.budget, unit="ep", dynamic_ncols=True)

    @property
    def left(self) -> int:
        """Simulated episodes left in the budget."""
        return self.budget - self.simulated

    @property
    def references(self) -> int:
        """Rollouts run so far besides the recorded episodes (counted in ``simulated``): Table 1's references,
        and the discarded padding of a vector step at an odd end of a batch."""
        return self.simulated - self.episode

    def run(self, action: np.ndarray) -> tuple[float, dict[str, Any]]:
        """One episode with ``action`` on the next context; returns its reward and info."""
        return self.run_many([action])[0]

    def run_many(self, actions: list[np.ndarray], contexts: list | None = None) -> list[tuple[float, dict[str, Any]]]:
        """One episode per action while the budget lasts, ``n_envs`` in parallel; (reward, info) each, in order.

        ``contexts`` (a Context per action) pins each episode's context instead of drawing the next one.
        """
        actions = [np.asarray(a, dtype=np.float32) for a in actions]
        results: list[tuple[float, dict[str, Any]]] = []
        single = self.env is not None
        for k in range(0, len(actions), self.n_envs):
            # each episode may need its Table 1 reference too; a vector step runs all n_envs environments
            fit = self.left // 2 if single else (self.n_envs if self.left >= 2 * self.n_envs else 0)
            if fit < 1:
                break
            chunk = actions[k : k + min(self.n_envs, fit)]
            ctxs = None if contexts is None else contexts[k : k + len(chunk)]
            if single:
                if ctxs is not None:
                    self.env.reset(options={"context": ctxs[0]})
                elif not self._fresh:
                    self.env.reset()
                infos = [self.env.step(chunk[0])[4]]
                self._fresh = False
            elif self.native is not None:
                infos = _native_step(self.native, chunk, ctxs)
            else:
                if ctxs is not None:
                    for i, ctx in enumerate(ctxs):
                        self.venv.env_method("reset", options={"context": ctx}, indices=[i])
                batch = np.stack(chunk + [chunk[-1]] * (self.n_envs - len(chunk)))
                _, _, _, all_infos = self.venv.step(batch)
                infos = list(all_infos[: len(chunk)])
            now = self._env_count()
            step_sims, self._counted = now - self._counted, now
            self.simulated += step_sims
            for info in infos:
                self.episode += 1
                self.history.write(history_row(self.episode, info))
                results.append((float(info["reward"]), info))
                if self._bar is not None:
                    self._bar.update(1)
                    self._bar.set_postfix(reward=f"{info['reward']:.3f}")
        return results

    def _env_count(self) -> int:
        if self.env is not None:
            return int(self.env.simulated_episodes)
        if self.native is not None:
            return int(self.native.simulated_episodes)
        return int(sum(self.venv.get_attr("simulated_episodes")))

    def close(self) -> None:
        self.history.close()
        if self._bar is not None:
            self._bar.close()
        for env in (self.env, self.venv, self.native):
            if env is not None:
                env.close()


def _native_step(venv, chunk: list[np.ndarray], contexts: list | None) -> list[dict[str, Any]]:
    """The infos of one step of the native vector environment with ``chunk``'s actions (padded to its
    ``num_envs`` with copies of the last), its sub-environments first pinned to ``contexts`` if given (the
    padding to the last of them)."""
    from admitgym.envs.vector import unbatch_info

    pad = venv.num_envs - len(chunk)
    if contexts is not None:
        venv.reset(options=[{"context": c} for c in [*contexts, *[contexts[-1]] * pad]])
    _, _, _, _, infos = venv.step(np.stack([*chunk, *[chunk[-1]] * pad]))
    return [unbatch_info(infos["final_info"], i) for i in range(len(chunk))]
