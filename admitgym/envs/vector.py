"""``admitgym/LimiterTuning-v0`` as a native vector environment: N episodes per ``step`` on the batched twin.

``gymnasium.make_vec("admitgym/LimiterTuning-v0", num_envs=N, vectorization_mode="vector_entry_point", ...)``
builds a :class:`LimiterTuningVectorEnv`; the keyword arguments are those of
:class:`~admitgym.envs.limiter_tuning.LimiterTuningEnv`. Sub-environment i is a ``LimiterTuningEnv`` that draws
its contexts and maps its actions exactly as a single environment does; only the rollouts differ in how they
run: one :func:`admitgym.sim.batch.run_batch` per ``step`` for the N episodes and the Table 1 reference rollouts
of the contexts not seen before. So ``reset(seed=s)`` followed by ``step`` gives, in sub-environment i, the
rewards and infos of a single environment reset with seed s + i (Gymnasium's convention), episode after episode.

Every episode is one step, so the environment resets a sub-environment in the same step that ends its episode
(``AutoresetMode.SAME_STEP``): the returned observation is the next episode's context, the ended episode's
observation and info are in ``infos["final_obs"]`` and ``infos["final_info"]``. ``infos`` is Gymnasium's dict
of arrays (each key with its ``_key`` mask); ``infos["final_info"]`` holds every reward term, the metrics, the
reference metrics, the context and the parameters, as a single environment's ``info`` does.

:class:`admitgym.envs.sb3.SB3VecEnv` adapts it to stable-baselines3's ``VecEnv`` (whose auto-reset is the
same step's too: ``infos[i]["terminal_observation"]``).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from admitgym.control.params import LimiterParams
from admitgym.envs.context import Context
from admitgym.envs.limiter_tuning import LimiterTuningEnv
from admitgym.envs.scoring import overrides_key, reward_terms, rollout_figures


def _key(context: Context, overrides: dict[str, Any]) -> tuple:
    return (context.key(), overrides_key(overrides))


def batch_metrics(
    jobs: Sequence[tuple[Context, LimiterParams, str, dict[str, Any]]], seeds: Sequence[int | None] | None = None
) -> list[dict[str, Any]]:
    """``rollout_metrics(context, params, variant, overrides, seed)`` of each job, the rollouts run in lockstep
    by :func:`admitgym.sim.batch.run_batch` (the same numbers as one rollout at a time)."""
    from admitgym.sim.batch import run_batch
    from admitgym.sim.scenario import load_scenario

    seeds = [None] * len(jobs) if seeds is None else list(seeds)
    scenarios = [load_scenario(ctx.scenario, {**(ov or {}), **ctx.overrides()}) for ctx, _, _, ov in jobs]
    seeds = [ctx.seed() if s is None else s for (ctx, *_), s in zip(jobs, seeds)]
    rollouts = run_batch(scenarios, [p for _, p, _, _ in jobs], [v for _, _, v, _ in jobs], seeds)
    return [rollout_figures(ctx, r) for (ctx, *_), r in zip(jobs, rollouts)]


def unbatch_info(infos: dict[str, Any], i: int) -> dict[str, Any]:
    """Sub-environment i's entries of a Gymnasium vector info dict (the ``_key`` masks dropped)."""
    out = {}
    for k, v in infos.items():
        if k.startswith("_"):
            continue
        mask = infos.get(f"_{k}")
        if mask is not None and not mask[i]:
            continue
        if isinstance(v, dict):
            out[k] = unbatch_info(v, i)
        else:
            x = v[i]
            out[k] = x.item() if isinstance(x, np.generic) else x
    return out


class _TwinPool:
    """Scenarios and twins kept across steps, per (scenario, overrides): a context seen again (training draws
    from a finite grid) skips the YAML, the model's set-up and the gains. A twin is lent to one robot of a batch
    at a time; at most ``max_twins`` are kept (least recently used dropped)."""

    def __init__(self, max_twins: int = 256, max_scenarios: int = 4096) -> None:
        self.max_twins, self.max_scenarios = max_twins, max_scenarios
        self._scenarios: OrderedDict[tuple, Any] = OrderedDict()
        self._free: OrderedDict[tuple, list[Any]] = OrderedDict()

    def scenario(self, key: tuple, context: Context, overrides: dict[str, Any]):
        sc = self._scenarios.get(key)
        if sc is None:
            from admitgym.sim.scenario import load_scenario

            sc = self._scenarios[key] = load_scenario(context.scenario, {**overrides, **context.overrides()})
            if len(self._scenarios) > self.max_scenarios:
                self._scenarios.popitem(last=False)
        self._scenarios.move_to_end(key)
        return sc

    def take(self, key: tuple, scenario: Any):
        free = self._free.get(key)
        if free:
            return free.pop()
        from admitgym.sim.twin import Twin

        return Twin(scenario)

    def give_back(self, key: tuple, twin: Any) -> None:
        self._free.setdefault(key, []).append(twin)
        self._free.move_to_end(key)
        while sum(len(v) for v in self._free.values()) > self.max_twins:
            k, v = next(iter(self._free.items()))
            v.pop()
            if not v:
                del self._free[k]


class LimiterTuningVectorEnv(VectorEnv):
    """N :class:`~admitgym.envs.limiter_tuning.LimiterTuningEnv` episodes per step, their rollouts in lockstep
    (see the module docstring). Arguments: ``num_envs`` and those of ``LimiterTuningEnv`` (``render_mode`` is
    not supported: render a single environment)."""

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}  # noqa: RUF012

    def __init__(self, num_envs: int = 1, max_episode_steps: int | None = 1, **kwargs: Any) -> None:
        if int(num_envs) != num_envs or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        if max_episode_steps not in (None, 1):
            raise ValueError(f"every episode is one step; max_episode_steps must be 1, got {max_episode_steps}")
        if kwargs.get("render_mode") is not None:
            raise ValueError("the vector environment does not render; render a single LimiterTuningEnv")
        self.num_envs = int(num_envs)
        self.envs = [LimiterTuningEnv(**kwargs) for _ in range(self.num_envs)]
        env = self.envs[0]
        self.single_observation_space = env.observation_space
        self.single_action_space = env.action_space
        self.observation_space = batch_space(env.observation_space, self.num_envs)
        self.action_space = batch_space(env.action_space, self.num_envs)
        self.render_mode = None
        self.references: OrderedDict[tuple, dict[str, Any]] = OrderedDict()  # Table 1's metrics per context
        self.reference_params = LimiterParams.paper()
        self.max_references = 4096
        self._pool = _TwinPool()
        self._obs = np.zeros(self.observation_space.shape, dtype=self.observation_space.dtype)

    @property
    def simulated_episodes(self) -> int:
        """Scenario rollouts run so far, the episodes and the Table 1 references, over all sub-environments
        (each sub-environment's ``simulated_episodes`` counts its episodes and the references its contexts
        were first to need, so the sub-environments' counters sum to this)."""
        return sum(env.simulated_episodes for env in self.envs)

    def reset(
        self,
        *,
        seed: int | Sequence[int | None] | None = None,
        options: dict[str, Any] | Sequence[dict[str, Any] | None] | None = None,
    ):
        """Reset every sub-environment: ``seed`` one int (sub-environment i gets ``seed + i``) or one per
        sub-environment; ``options`` one dict for all, or one dict (or None) per sub-environment, e.g.
        ``[{"context": c0}, {"context": c1}]`` pins each one's context (a pinned context draws nothing)."""
        if options is None or isinstance(options, dict):
            per_env: list[dict[str, Any] | None] = [options] * self.num_envs
        else:
            per_env = list(options)
            if len(per_env) != self.num_envs:
                raise ValueError(f"options: {len(per_env)} option dicts for num_envs={self.num_envs}")
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: {len(seeds)} seeds for num_envs={self.num_envs}")
        infos: dict[str, Any] = {}
        for i, (env, s, o) in enumerate(zip(self.envs, seeds, per_env)):
            obs, info = env.reset(seed=s, options=o)
            self._obs[i] = obs
            infos = self._add_info(infos, info, i)
        return self._obs.copy(), infos

    def _reference_jobs(self, contexts: list[Context], overrides: list[dict[str, Any]]) -> tuple[list, dict]:
        """The keys of the contexts' Table 1 references, and the reference jobs missing from the cache."""
        keys = [_key(c, o) for c, o in zip(contexts, overrides)]
        missing: dict[tuple, tuple] = {}
        for k, c, o in zip(keys, contexts, overrides):
            if k not in self.references and k not in missing:
                missing[k] = (c, self.reference_params, "cP", o)
        return keys, missing

    def step(self, actions: np.ndarray):
        actions = np.asarray(actions)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions must have shape {self.action_space.shape}, got {actions.shape}")
        if any(env.context is None for env in self.envs):
            raise RuntimeError("call reset() before step()")
        contexts = [env.context for env in self.envs]
        params = [env.params_for(a) for env, a in zip(self.envs, actions)]
        overrides = [env.overrides_for(c) for env, c in zip(self.envs, contexts)]
        keys, missing = self._reference_jobs(contexts, overrides)
        jobs = [(c, p, "cP", o) for c, p, o in zip(contexts, params, overrides)] + list(missing.values())
        metrics = self._run(jobs, keys + list(missing))
        for k, m in zip(missing, metrics[self.num_envs :]):
            self.references[k] = m
        first = [keys.index(k) for k in missing]
        for i, env in enumerate(self.envs):  # its episode, and the references its context was first to need
            env.simulated_episodes += 1 + first.count(i)
        rewards = np.zeros(self.num_envs)
        infos: dict[str, Any] = {}
        for i, env in enumerate(self.envs):
            ref = self.references[keys[i]]
            self.references.move_to_end(keys[i])
            terms = reward_terms(metrics[i], ref, env.weights, per_joint=env.per_joint)
            info = {
                **terms,
                "metrics": metrics[i],
                "reference": dict(ref),
                "context": contexts[i].to_dict(),
                "params": params[i].to_dict(),
            }
            rewards[i] = float(terms["reward"])
            final_obs = contexts[i].observation()
            infos = self._add_info(infos, {"final_obs": final_obs, "final_info": info}, i)
            obs, reset_info = env.reset()  # SAME_STEP autoreset: the next episode's context
            self._obs[i] = obs
            infos = self._add_info(infos, reset_info, i)
        while len(self.references) > self.max_references:
            self.references.popitem(last=False)
        terminated = np.ones(self.num_envs, dtype=bool)
        truncated = np.zeros(self.num_envs, dtype=bool)
        return self._obs.copy(), rewards, terminated, truncated, infos

    def _run(self, jobs: list[tuple], keys: list[tuple]) -> list[dict[str, Any]]:
        """``batch_metrics(jobs)`` on the pool's scenarios and twins (each job's key: its context and overrides)."""
        from admitgym.sim.batch import run_batch

        scenarios = [self._pool.scenario(k, c, o) for k, (c, _, _, o) in zip(keys, jobs)]
        twins = [self._pool.take(k, sc) for k, sc in zip(keys, scenarios)]
        try:
            rollouts = run_batch(scenarios, [p for _, p, _, _ in jobs], [v for _, _, v, _ in jobs],
                                 [c.seed() for c, *_ in jobs], twins=twins)  # fmt: skip
        finally:
            for k, tw in zip(keys, twins):
                self._pool.give_back(k, tw)
        return [rollout_figures(c, r) for (c, *_), r in zip(jobs, rollouts)]

    def close_extras(self, **kwargs: Any) -> None:
        for env in self.envs:
            env.close()


def make_vector_env(num_envs: int = 1, **kwargs: Any) -> LimiterTuningVectorEnv:
    """The ``vector_entry_point`` of ``admitgym/LimiterTuning-v0``."""
    return LimiterTuningVectorEnv(num_envs=num_envs, **kwargs)
