"""The black-box tuners' episodes per CPU-second: ``agents.episode_runner.EpisodeRunner.run_many`` (random search's and
CMA-ES's loop) with ``vector: subproc`` against ``vector: native`` at ``n_envs`` 1 and 8, side by side.

Every variant is a fresh runner on the default training config's environment (contact and hand, train
contexts, twins; the tuners' ``wide`` space) seeded alike, given the same random actions on drawn contexts, and
pays the Table 1 references its caches miss (``rollouts`` counts them: the native runner's one cache against
one per subprocess). CPU time is this process's plus, for ``subproc``, its worker processes' (from
``/proc/PID/stat``), over the ``run_many`` calls only (start-up excluded). The variants are interleaved,
repeated, the best of the repeats is reported, and native / subproc is printed per ``n_envs``. Not a test:
the other programs on the machine move the numbers (the load average is printed).

    python benchmarks/bench_tuners.py [--episodes 48] [--repeats 2] [--sizes 1 8]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np


def _worker_cpu_s(runner) -> float:
    """CPU seconds (user + system) of a runner's SubprocVecEnv workers so far (0 without workers)."""
    if runner.venv is None:
        return 0.0
    tick = os.sysconf("SC_CLK_TCK")
    total = 0
    for p in runner.venv.processes:
        fields = Path(f"/proc/{p.pid}/stat").read_text().rsplit(")", 1)[1].split()
        total += int(fields[11]) + int(fields[12])  # utime, stime (fields 14 and 15 of stat)
    return total / tick


def measure(cfg: dict, actions: np.ndarray, seed: int) -> tuple[float, float, int]:
    """(CPU s, wall s, rollouts) of ``len(actions)`` episodes of a fresh EpisodeRunner on ``cfg``."""
    from agents.episode_runner import EpisodeRunner

    with tempfile.TemporaryDirectory() as out:
        runner = EpisodeRunner(cfg, Path(out), seed, budget=10**9, progress=False)
        try:
            c0, w0, t0 = time.process_time(), _worker_cpu_s(runner), time.perf_counter()
            results = runner.run_many(list(actions))
            wall = time.perf_counter() - t0
            cpu = time.process_time() - c0 + _worker_cpu_s(runner) - w0
        finally:
            runner.close()
    assert len(results) == len(actions)
    return cpu, wall, runner.simulated


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=48, help="episodes per variant (a multiple of every size)")
    ap.add_argument("--sizes", type=int, nargs="*", default=[1, 8])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    from agents.cmaes import wide_config
    from agents.train_config import validate_config

    actions = np.random.default_rng(args.seed).uniform(-1, 1, (args.episodes, 4))
    variants = [(mode, n) for n in args.sizes for mode in ("subproc", "native")]
    best: dict[tuple[str, int], tuple[float, float, int]] = {}
    for _ in range(args.repeats):
        for mode, n in variants:
            cfg = wide_config(validate_config({"n_envs": n, "vector": mode}))
            cpu, wall, rollouts = measure(cfg, actions, args.seed)
            old = best.get((mode, n))
            best[(mode, n)] = (min(cpu, old[0]), min(wall, old[1]), rollouts) if old else (cpu, wall, rollouts)
    print(f"EpisodeRunner.run_many, {args.episodes} random-search episodes per variant (default config: contact")
    print(f"and hand, train contexts, twins); best of {args.repeats} interleaved repeats; load average")
    print(f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    head = ("n_envs", "vector", "rollouts", "CPU s", "wall s", "episodes/CPU-s", "episodes/wall-s")
    print("".join(f"{h:>16s}" for h in head))
    for mode, n in variants:
        cpu, wall, rollouts = best[(mode, n)]
        row = (
            n,
            mode,
            rollouts,
            f"{cpu:.2f}",
            f"{wall:.2f}",
            f"{args.episodes / cpu:.2f}",
            f"{args.episodes / wall:.2f}",
        )
        print("".join(f"{x!s:>16s}" for x in row))
    for n in args.sizes:
        (cs, ws, _), (cn, wn, _) = best[("subproc", n)], best[("native", n)]
        print(f"n_envs {n}: native / subproc = {cs / cn:.2f}x episodes per CPU-second, {ws / wn:.2f}x per wall-second")


if __name__ == "__main__":
    main()
