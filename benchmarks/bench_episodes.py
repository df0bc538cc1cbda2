"""The tuners' rollouts (Optuna trials, the selection) on the batched twin against one rollout per job.

A batch of trials like an Optuna study's (``--trials`` parameter sets on the same ``--contexts`` training
contexts, half contact, half hand, full scenario lengths), run in this process both ways, in alternating
rounds: ``agents.selection.EpisodePool(1).map`` (jobs of one context share a twin; one ``run_batch`` per
round) and one ``rollout_metrics`` per job. Prints CPU seconds per rollout and the ratio; the results are the
same bit for bit (tests/test_agents_selection.py).

Run: python benchmarks/bench_episodes.py [--trials 4] [--contexts 8] [--rounds 2]
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", type=int, default=4)
    ap.add_argument("--contexts", type=int, default=8)
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    import agents
    from admitgym.control.params import LimiterParams
    from admitgym.envs.space import params_from_unit
    from agents.env_factory import make_env
    from agents.selection import EpisodePool, _episode, pinned_contexts

    cfg = agents.load_config("configs/train/two-mode.yaml")
    env = make_env(cfg)
    ctxs = pinned_contexts(cfg, args.contexts, 1, 0)
    ovs = [env.overrides_for(c) for c in ctxs]
    env.close()
    rng = np.random.default_rng(0)
    sets = [params_from_unit(rng.uniform(size=4), LimiterParams.paper()) for _ in range(args.trials)]
    jobs = [(c, o, p) for p in sets for c, o in zip(ctxs, ovs)]
    cpu = {"batched": [], "one per job": []}
    for _ in range(args.rounds):
        t = time.process_time()
        EpisodePool(1).map(jobs)
        cpu["batched"].append(time.process_time() - t)
        t = time.process_time()
        [_episode(j) for j in jobs]
        cpu["one per job"].append(time.process_time() - t)
    per = {k: min(v) / len(jobs) for k, v in cpu.items()}
    print(f"{len(jobs)} rollouts ({args.trials} sets x {args.contexts} contexts), best of {args.rounds} rounds, CPU s")
    for k, v in per.items():
        print(f"  {k:12s} {v * 1e3:8.1f} ms per rollout")
    print(f"  batched / one per job: {per['batched'] / per['one per job']:.2f}x CPU "
          f"({per['one per job'] / per['batched']:.2f}x the rollouts per CPU-second)")  # fmt: skip


if __name__ == "__main__":
    main()
