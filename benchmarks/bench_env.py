"""Throughput of the tuning environment: episodes per second per core of one ``LimiterTuning-v0`` environment
(``gymnasium.make``) against the native vector environment (``gymnasium.make_vec(...,
vectorization_mode="vector_entry_point")``, every step one lockstep batch on the batched twin) with N = 8 and
64 sub-environments, all in this one process (one core).

Every variant starts from a fresh environment (construction included) and draws its contexts from the config's
``train`` set (with its twins) with the same seed and the same random actions; each pays the Table 1 reference
rollouts of the contexts it has not seen (the reward's normalisation): their number is printed beside. The
variants are interleaved, repeated, and the best of the repeats is reported. (That the vector environment
gives the rewards of single environments is ``tests/test_envs_vector.py``'s.)

    python benchmarks/bench_env.py [--episodes 64] [--repeats 3] [--sizes 8 64]
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

import admitgym.envs  # noqa: F401  (registers the environment)


def single(episodes: int, actions: np.ndarray, seed: int, kwargs: dict) -> tuple[float, int]:
    """Seconds of ``episodes`` episodes of one environment (construction included), and its reference rollouts."""
    t0 = time.perf_counter()
    env = gym.make("admitgym/LimiterTuning-v0", **kwargs)
    env.reset(seed=seed)
    for a in actions[:episodes]:
        env.step(a)
        env.reset()
    return time.perf_counter() - t0, env.unwrapped.references.misses


def vector(n: int, episodes: int, actions: np.ndarray, seed: int, kwargs: dict) -> tuple[float, int]:
    """Seconds of ``episodes`` episodes of the vector environment with ``n`` sub-environments."""
    t0 = time.perf_counter()
    venv = gym.make_vec("admitgym/LimiterTuning-v0", num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    venv.reset(seed=seed)
    for k in range(episodes // n):
        venv.step(actions[k * n : (k + 1) * n])
    return time.perf_counter() - t0, len(venv.references)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=64)
    ap.add_argument("--sizes", type=int, nargs="*", default=[8, 64])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    kwargs: dict = {}
    actions = np.random.default_rng(args.seed).uniform(-1, 1, (args.episodes, 4)).astype(np.float32)
    runs = {"single env": (args.episodes, lambda: single(args.episodes, actions, args.seed, kwargs))}
    for n in args.sizes:
        e = args.episodes // n * n
        runs[f"vector env N={n}"] = (e, lambda n=n, e=e: vector(n, e, actions, args.seed, kwargs))
    best: dict[str, float] = {}
    refs: dict[str, int] = {}
    for _ in range(args.repeats):
        for name, (episodes, run) in runs.items():
            wall, refs[name] = run()
            best[name] = max(best.get(name, 0.0), episodes / wall)
    load = os.getloadavg()[0]
    print(f"{args.episodes} episodes of LimiterTuning-v0's default config (contact and hand, train contexts, twins),")
    print(f"random actions; one core; best of {args.repeats} interleaved repeats; load {load:.2f} on {os.cpu_count()}")
    print(f"{'':20s}{'episodes / s / core':>20s}{'x single':>10s}{'reference rollouts':>20s}")
    for name in runs:
        print(f"{name:20s}{best[name]:>20.2f}{best[name] / best['single env']:>10.2f}{refs[name]:>20d}")


if __name__ == "__main__":
    main()
