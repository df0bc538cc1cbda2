"""Where a schedule loses the pole: runs a scheduled profile on the held-out contact episodes (the whole grid x
``--seeds`` replicates, as the evaluation draws them, or a random ``--episodes`` of them) and counts the
separations after first contact: episodes and contexts that lose the pole, by stiffness class, how long the
gaps last, and whether set 1 was active in the 100 ms before each (docs/two-mode.md).

    python scripts/contact_losses_by_set.py --profile P.yaml [--seeds 5] [--episodes 0] [--seed 1]
"""

from __future__ import annotations

import argparse
import ast
from collections import Counter

import numpy as np

from admitgym import profile as prof
from admitgym.envs.scoring import episode_metrics
from admitgym.evaluation.episodes import plan_episodes
from admitgym.sim.rollout import run_scenario
from admitgym.sim.scenario import load_scenario

BEFORE = 50  # ticks (100 ms at 2 ms)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--profile", required=True, help="a scheduled profile (schema version 2)")
    ap.add_argument("--seeds", type=int, default=5, help="replicates per held-out context (default 5)")
    ap.add_argument("--episodes", type=int, default=0, help="a random draw of this many episodes (0: all)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the draw (default 1)")
    args = ap.parse_args()
    sched = prof.load(args.profile).limiter
    plan = plan_episodes(["contact"], None, "heldout", 0, seeds=args.seeds)
    pick = range(len(plan))
    if 0 < args.episodes < len(plan):
        pick = sorted(np.random.default_rng(args.seed).choice(len(plan), args.episodes, replace=False))
    lost, contexts, by_class, gaps = 0, set(), Counter(), []
    seps = after_set1 = 0
    for i in pick:
        ep = plan[i]
        sc = load_scenario(ep.scenario, ep.overrides_dict())
        r = run_scenario(sc, sched, seed=ep.seed)
        if episode_metrics(r)["contact_losses"] == 0:
            continue
        lost += 1
        contexts.add(ep.key())
        c = r.contact.astype(int)
        first = int(np.argmax(c))
        ends = [k for k in range(first + 1, len(c)) if c[k - 1] == 1 and c[k] == 0]
        for k in ends:
            back = np.flatnonzero(c[k:])
            gaps.append(int(back[0]) if back.size else len(c) - k)
        group = ep.group  # the context: "(scenario, dead time, servo frequency, stiffness class, stiffness, ...)"
        try:
            cls = ast.literal_eval(group)[3] if isinstance(group, str) else group[3]
        except (ValueError, SyntaxError, TypeError, IndexError):
            cls = "?"
        by_class[cls] += len(ends)
        seps += len(ends)
        after_set1 += sum(bool((r.active_set[max(0, k - BEFORE) : k] > 0).any()) for k in ends)
    n = len(pick)
    print(f"{lost} of {n} held-out contact episodes lost the pole ({len(contexts)} contexts); {seps} separations, "
          f"{after_set1} with set 1 active in the 100 ms before")  # fmt: skip
    if gaps:
        g = np.asarray(gaps) * 0.002
        print(f"gaps: median {np.median(g):.3f} s, {int((g >= 0.05).sum())} of {g.size} at least 50 ms")
    print("separations by pole stiffness class:", dict(by_class))


if __name__ == "__main__":
    main()
