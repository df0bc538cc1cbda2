"""Throughput of the tuning environment: episodes per second for 1 and 2 parallel environments.

Also the share of the time spent in the twin's rollout (``admitgym.sim.rollout.run_scenario``, reference
rollouts included) against the whole episode (reset, action map, scenario loading, metrics, reward). Goal: at
least 80 %, i.e. the throughput is limited by the physics, not by the environment.

    python benchmarks/bench_env.py [--episodes 60] [--config configs/train/quick.yaml]
"""

from __future__ import annotations

import argparse
import functools
import time

import gymnasium as gym
import numpy as np


def _timed_env(cfg):
    """An environment whose rollouts are timed (module-level, so SubprocVecEnv can pickle it)."""
    import admitgym.sim.rollout as rollout
    from agents.common import make_env

    if not hasattr(rollout, "_bench_time"):
        original = rollout.run_scenario

        def timed(*a, **k):
            t = time.perf_counter()
            try:
                return original(*a, **k)
            finally:
                rollout._bench_time += time.perf_counter() - t

        rollout._bench_time = 0.0
        rollout.run_scenario = timed
    return _Timed(make_env(cfg))


class _Timed(gym.Wrapper):
    """Forwards to the environment; ``physics_time()`` reads this process's rollout clock."""

    def physics_time(self) -> float:
        return _physics_time()


def _physics_time() -> float:
    import admitgym.sim.rollout as rollout

    return getattr(rollout, "_bench_time", 0.0)


def bench_single(cfg, episodes: int, seed: int) -> dict[str, float]:
    env = _timed_env(cfg)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    p0, t0 = _physics_time(), time.perf_counter()
    for i in range(episodes):
        if i:
            env.reset()
        env.step(rng.uniform(-1, 1, 4).astype(np.float32))
    wall = time.perf_counter() - t0
    return {"eps": episodes / wall, "wall": wall, "physics": (_physics_time() - p0) / wall}


def bench_parallel(cfg, episodes: int, n_envs: int, seed: int) -> dict[str, float]:
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = SubprocVecEnv([functools.partial(_timed_env, cfg) for _ in range(n_envs)])
    venv.seed(seed)
    venv.reset()
    rng = np.random.default_rng(seed)
    venv.step(rng.uniform(-1, 1, (n_envs, 4)).astype(np.float32))  # warm-up: imports in the workers
    steps = max(1, episodes // n_envs)
    p0 = sum(venv.env_method("physics_time"))
    t0 = time.perf_counter()
    for _ in range(steps):
        venv.step(rng.uniform(-1, 1, (n_envs, 4)).astype(np.float32))
    wall = time.perf_counter() - t0
    physics = (sum(venv.env_method("physics_time")) - p0) / (n_envs * wall)
    venv.close()
    return {"eps": steps * n_envs / wall, "wall": wall, "physics": physics}


def main() -> None:
    import agents

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=60)
    ap.add_argument("--config", default="configs/train/quick.yaml")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    cfg = agents.load_config(args.config)
    one = bench_single(cfg, args.episodes, args.seed)
    two = bench_parallel(cfg, args.episodes, 2, args.seed)
    print(f"config {args.config}, {args.episodes} episodes each (random actions, new contexts as drawn)")
    print(f"{'':28s}{'1 env (in process)':>20s}{'2 envs (SubprocVecEnv)':>26s}")
    print(f"{'episodes / s':28s}{one['eps']:>20.2f}{two['eps']:>26.2f}")
    print(f"{'wall s':28s}{one['wall']:>20.1f}{two['wall']:>26.1f}")
    print(f"{'speed-up':28s}{1.0:>20.2f}{two['eps'] / one['eps']:>26.2f}")
    print(f"{'time in twin rollout':28s}{one['physics']:>20.1%}{two['physics']:>26.1%}")
    ok = min(one["physics"], two["physics"]) >= 0.8
    print("goal: >= 80 % of the time in the twin's rollout:", "met" if ok else "NOT met")


if __name__ == "__main__":
    main()
