"""Sweep throughput: trials per minute with Ray Tune on a local instance of 1 and 2 CPUs, and the speed-up.

Each trial is a real one (random search on the contact scenario, then a held-out evaluation and a profile
export), as in configs/sweep/tiny.yaml but with a few more episodes, 1 CPU each. Ray's start is not timed
(:func:`admitgym.studies.sweep.run_sweep` times the trials); the workers' first imports are. Goal: >= 1.8x with 2 CPUs
(the trials are independent).

    .venv/bin/python benchmarks/bench_sweep.py [--trials 8] [--episodes 40] [--repeat 2]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def sweep_config(trials: int, episodes: int) -> dict:
    return {
        "name": "bench",
        "train": {
            "episodes": episodes,
            "n_envs": 1,
            "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
        },
        "grid": {"method": ["random"], "seed": {"range": [0, trials]}},
        "evaluation": {"scenarios": ["contact"], "episodes": 1, "contexts": "heldout", "overrides": {"duration": 1.8}},
        "resources": {"num_cpus": 1},
    }


def measure(workers: int, trials: int, episodes: int) -> tuple[float, float]:
    """(trials per minute, wall s) with ``workers`` single-CPU trials at a time."""
    from admitgym.studies.sweep import run_sweep

    with tempfile.TemporaryDirectory() as tmp:
        summary = run_sweep(sweep_config(trials, episodes), Path(tmp) / "bench", num_cpus=workers, log=lambda s: None)
    assert summary["ok"] == trials, f"{summary['ok']} of {trials} trials finished"
    return 60.0 * trials / summary["wall_s"], summary["wall_s"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=8)
    ap.add_argument("--episodes", type=int, default=40, help="tuning episodes per trial")
    ap.add_argument("--repeat", type=int, default=2, help="interleaved repetitions; the best of each is shown")
    args = ap.parse_args()
    import os

    runs: dict[int, list[tuple[float, float]]] = {1: [], 2: []}
    loads = []
    for _ in range(args.repeat):  # interleaved, best of each: other processes on the machine add noise
        for w in (1, 2):
            runs[w].append(measure(w, args.trials, args.episodes))
            loads.append(os.getloadavg()[0])
    res = {w: max(r) for w, r in runs.items()}
    print(f"{'workers':>8s} {'trials':>7s} {'wall s':>8s} {'trials/min':>11s}")
    for w, (tpm, wall) in res.items():
        print(f"{w:8d} {args.trials:7d} {wall:8.1f} {tpm:11.1f}")
    speedup = res[2][0] / res[1][0]
    print(f"speed-up with 2 workers: {speedup:.2f}x (goal >= 1.8x; best of {args.repeat} interleaved runs)")
    if max(loads) > 2.5:
        print(f"note: the load average reached {max(loads):.1f}: other processes shared the cores")
    return 0


if __name__ == "__main__":
    sys.exit(main())
