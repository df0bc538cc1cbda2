"""The evaluation's two paths side by side: one rollout per job against chunks on the batched twin.

The plan is ``admitgym.evaluation.episodes``'s own: a slice of the ``heldout`` grid of
``configs/envs/limiter_tuning.yaml`` (every context of each scenario with ``--fraction 1``; else that fraction of
them, drawn by ``plan_episodes``), ``--seeds`` replicates per context (each on its drawn twin, with its own noise
seed), and the 3 controllers of ``evaluate`` (a profile in the middle of the action box, Table 1, cN):
``grid x seeds x 3`` rollouts with their metrics. Both paths run the same jobs through
:func:`admitgym.evaluation.episodes.run_jobs` over ``--workers`` spawned processes (the pool's start-up included, as
in ``evaluate``): ``batch=False``, one ``run_episode`` per job, and ``batch=True``, chunks of episodes of one
scenario on ``run_batch`` with each episode's twin built once. The runs alternate (per-job first, then batched
first, ...), ``--repeats`` of each; the best of each is reported, as rollouts per second, with their ratio, and the
wall time of the full held-out evaluation of the same scenarios projected from each (linear in the number of
rollouts; the slice keeps the scenarios' proportions). The two paths' metrics are checked equal. The machine is
shared: the load average is printed with each run, and the CPU time of the workers (``RUSAGE_CHILDREN``: the pool's
processes, reaped at its end; with ``--workers 1`` this process's own), which the other programs on the machine
disturb less than the wall time.

    python benchmarks/bench_eval.py [--fraction 0.125] [--seeds 5] [--workers 2] [--repeats 3]
                                    [--scenarios contact hand]
"""

from __future__ import annotations

import argparse
import os
import resource
import time


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fraction", type=float, default=0.125, help="share of each scenario's held-out contexts")
    ap.add_argument("--seeds", type=int, default=5, help="replicates per context")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--scenarios", nargs="+", default=["contact", "hand"])
    args = ap.parse_args()
    if not 0.0 < args.fraction <= 1.0:
        raise SystemExit(f"--fraction must lie in (0, 1], got {args.fraction}")
    import numpy as np

    from admitgym.control.params import LimiterParams
    from admitgym.envs.action import ActionMap
    from admitgym.evaluation.episodes import plan_chunks, plan_episodes, run_jobs

    paper = LimiterParams.paper()
    profile = ActionMap().to_params(np.zeros(4), paper, 1)  # a profile in the action box's middle
    spec = {"profile": (profile, "cP"), "paper": (paper, "cP"), "cN": (paper, "cN")}
    plan, full = [], 0
    for s in args.scenarios:
        n = len({e.group for e in plan_episodes([s], contexts="heldout", seeds=1)})
        full += n * args.seeds * len(spec)
        k = max(1, round(n * args.fraction))
        plan += plan_episodes([s], episodes=k if k < n else None, contexts="heldout", seeds=args.seeds, seed=0)
    jobs = [(ep, who, *spec[who]) for ep in plan for who in spec]
    counts = {s: sum(e.scenario == s for e in plan) // args.seeds for s in args.scenarios}
    chunks = plan_chunks(jobs, args.workers)
    print(
        f"plan: {', '.join(f'{s} {c} contexts' for s, c in counts.items())} of the held-out grid x {args.seeds} "
        f"replicates x {len(spec)} controllers = {len(jobs)} rollouts; {args.workers} workers; batched: "
        f"{len(chunks)} chunks of {min(map(len, chunks)) // 3}-{max(map(len, chunks)) // 3} episodes"
    )
    best = {False: float("inf"), True: float("inf")}
    best_cpu = dict(best)
    ref = None
    for rep in range(args.repeats):
        for batch in (False, True) if rep % 2 == 0 else (True, False):
            t0, c0 = time.perf_counter(), _cpu_s()
            got = run_jobs(jobs, workers=args.workers, batch=batch)
            wall, cpu = time.perf_counter() - t0, _cpu_s() - c0
            best[batch] = min(best[batch], wall)
            best_cpu[batch] = min(best_cpu[batch], cpu)
            if ref is None:
                ref = got
            elif repr(got) != repr(ref):  # equal reprs: equal figures, bit for bit (NaN included)
                raise SystemExit("the two paths gave different metrics")
            name = "batched" if batch else "per job"
            print(
                f"  run {rep + 1} {name:8s} {wall:7.1f} s wall  {len(jobs) / wall:6.2f} rollouts/s  "
                f"{cpu:7.1f} s CPU  {len(jobs) / cpu:6.2f} rollouts/CPU-s  load average {os.getloadavg()[0]:.2f}"
            )
    rate = {b: len(jobs) / best[b] for b in best}
    crate = {b: len(jobs) / best_cpu[b] for b in best}
    print(
        f"best of {args.repeats}, same plan, metrics equal; the full held-out evaluation ({full} rollouts) projected:"
    )
    print(
        f"  {'':8s} {'rollouts/s':>10s} {'full, wall':>10s} {'rollouts/CPU-s':>14s} "
        f"{'full, CPU / ' + str(args.workers):>12s}"
    )
    for b, name in ((False, "per job"), (True, "batched")):
        print(
            f"  {name:8s} {rate[b]:10.2f} {full / rate[b]:8.0f} s {crate[b]:14.2f} "
            f"{full / crate[b] / args.workers:10.0f} s"
        )
    print(
        f"  batched / per job: {rate[True] / rate[False]:.2f}x rollouts/s (wall), "
        f"{crate[True] / crate[False]:.2f}x rollouts per CPU-second, on {args.workers} workers"
    )


def _cpu_s() -> float:
    """CPU seconds (user + system) of this process and its reaped children."""
    me, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime


if __name__ == "__main__":
    main()
