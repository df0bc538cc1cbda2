"""Which set a schedule was in when the arm lost the pole: runs a scheduled profile on a random draw of the
held-out contact episodes and, for every separation after first contact, says whether set 1 was active in the
100 ms before it (docs/two-mode.md).

    python scripts/contact_losses_by_set.py --profile P.yaml [--episodes 40] [--seed 1]
"""

from __future__ import annotations

import argparse

import numpy as np

from admitgym import profile as prof
from admitgym.envs.scoring import episode_metrics
from admitgym.sim.rollout import run_scenario
from admitgym.sim.scenario import load_scenario
from agents.evaluation import plan_episodes

BEFORE = 50  # ticks (100 ms at 2 ms)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--profile", required=True, help="a scheduled profile (schema version 2)")
    ap.add_argument("--episodes", type=int, default=40, help="held-out contact episodes drawn (default 40)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the draw (default 1)")
    args = ap.parse_args()
    sched = prof.load(args.profile).limiter
    plan = plan_episodes(["contact"], None, "heldout", 0, seeds=1)
    pick = np.random.default_rng(args.seed).choice(len(plan), min(args.episodes, len(plan)), replace=False)
    lost = seps = after_set1 = 0
    for i in pick:
        ep = plan[i]
        r = run_scenario(load_scenario(ep.scenario, ep.overrides_dict()), sched, seed=ep.seed)
        if episode_metrics(r)["contact_losses"] == 0:
            continue
        lost += 1
        c = r.contact.astype(int)
        ends = [k for k in range(int(np.argmax(c)) + 1, len(c)) if c[k - 1] == 1 and c[k] == 0]
        in1 = sum(bool((r.active_set[max(0, k - BEFORE) : k] > 0).any()) for k in ends)
        seps, after_set1 = seps + len(ends), after_set1 + in1
        print(f"{ep.key()}: {len(ends)} separation(s), {in1} with set 1 active in the 100 ms before")
    print(f"{lost} of {len(pick)} episodes lost contact; {seps} separations, {after_set1} with set 1 active before")


if __name__ == "__main__":
    main()
