"""Wall time of the full held-out evaluation on the batched twin, over two processes.

The evaluation of ``agents/evaluation.py``, with every held-out context instead of a sample: every context of
the ``heldout`` grid of ``configs/envs/limiter_tuning.yaml`` for each of the 3 scenarios (contact, hand, circle,
at their full durations), 5 noise seeds per context (the context's own seed + 0..4), and 3 controllers per
episode (a profile, Table 1, cN): ``3 x grid x 5 x 3`` rollouts and their metrics
(``admitgym.envs.scoring.episode_metrics``). Each process takes every other context; per chunk of up to
``run_batch``'s lockstep size of contexts of one scenario it builds the twins once and runs the 15 (seed,
controller) batches on them.

``--fraction f`` runs the first f of each scenario's contexts (spread over the grid) and also prints the time
projected to the whole grid (linear in the number of contexts). Reports the load average: the machine is shared.

    python benchmarks/bench_eval.py [--fraction 0.125] [--processes 2]
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time

SCENARIOS = ("contact", "hand", "circle")
SEEDS = 5


def _run(contexts: list) -> tuple[int, float]:
    """Rollouts and metrics of every (seed, controller) on ``contexts`` (one process)."""
    from admitgym.control.params import LimiterParams
    from admitgym.envs.action import ActionMap
    from admitgym.envs.scoring import episode_metrics
    from admitgym.sim import Twin, load_scenario
    from admitgym.sim.batch import MAX_BATCH, run_batch

    paper = LimiterParams.paper()
    profile = ActionMap().to_params(__import__("numpy").zeros(4), paper, 1)  # a profile in the action box's middle
    controllers = [(profile, "cP"), (paper, "cP"), (paper, "cN")]
    t0 = time.process_time()
    n = 0
    for start in range(0, len(contexts), MAX_BATCH):
        chunk = contexts[start : start + MAX_BATCH]
        scen = [load_scenario(c.scenario, c.overrides()) for c in chunk]
        twins = [Twin(s) for s in scen]
        for s in range(SEEDS):
            seeds = [c.seed() + s for c in chunk]
            for params, variant in controllers:
                for r in run_batch(scen, params, variant, seeds, twins=twins):
                    episode_metrics(r)
                    n += 1
    return n, time.process_time() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fraction", type=float, default=1.0)
    ap.add_argument("--processes", type=int, default=2)
    args = ap.parse_args()
    from admitgym.envs.context import context_set, load_env_config

    cfg = load_env_config()
    work = []
    full = 0
    for s in SCENARIOS:
        grid = context_set({**cfg, "scenarios": [s]}, "heldout").grid()
        full += len(grid)
        k = max(1, round(len(grid) * args.fraction))
        step = len(grid) / k
        work += [grid[int(i * step)] for i in range(k)]
    parts = [work[i :: args.processes] for i in range(args.processes)]  # each process: every other context
    t0 = time.perf_counter()
    with mp.get_context("spawn").Pool(args.processes) as pool:
        results = pool.map(_run, parts)
    wall = time.perf_counter() - t0
    n = sum(r[0] for r in results)
    cpu = sum(r[1] for r in results)
    load = os.getloadavg()[0]
    print(f"held-out grid: {full} contexts over {len(SCENARIOS)} scenarios x {SEEDS} seeds x 3 controllers")
    print(f"ran {len(work)} contexts ({n} rollouts with metrics) on {args.processes} processes: {wall:.1f} s wall, "
          f"{cpu:.1f} s CPU; load average {load:.2f} on {os.cpu_count()} cores")  # fmt: skip
    if len(work) < full:
        print(f"projected to the whole grid ({full * SEEDS * 3} rollouts): {wall * full / len(work):.0f} s wall")


if __name__ == "__main__":
    main()
