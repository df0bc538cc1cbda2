"""What a switching rule could see: |f| (after the dead zone) and |v| (the commanded velocity) per phase of the
contact and hand scenarios, under Table 1, on held-out contexts. Prints the table quoted in
admitgym/control/schedule.py's docstring and docs/tuning.md. With ``--profile`` (a scheduled profile) the
rollouts run that schedule instead, and a column gives the share of ticks in set 1 (docs/two-mode.md).

    python scripts/switching_signals.py [--contexts 3] [--seed 0] [--profile P.yaml]
"""

from __future__ import annotations

import argparse

import numpy as np

from admitgym.control.params import LimiterParams
from admitgym.envs.context import context_set, load_env_config
from admitgym.envs.scoring import rollout_metrics


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--contexts", type=int, default=3, help="held-out contexts per scenario (default 3)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the context draw (default 0)")
    ap.add_argument("--profile", help="run this (scheduled) profile instead of Table 1")
    args = ap.parse_args()
    limiter = LimiterParams.paper()
    if args.profile:
        from admitgym import profile as prof

        limiter = prof.load(args.profile).limiter
    grid = context_set(load_env_config(), "heldout").grid()
    rng = np.random.default_rng(args.seed)
    cols = ("|f| p50", "|f| p95", "|v| p50", "|v| p95", "in set 1")
    print(f"{'scenario':8s} {'phase':12s} {'contact':>7s} " + " ".join(f"{c:>8s}" for c in cols))
    for scen in ("contact", "hand"):
        ctxs = [c for c in grid if c.scenario == scen]
        pick = [ctxs[i] for i in rng.choice(len(ctxs), min(args.contexts, len(ctxs)), replace=False)]
        rolls = [rollout_metrics(c, limiter, keep_rollout=True)["rollout"] for c in pick]
        n = min(len(r.t) for r in rolls)
        for q in range(4):
            s = slice(q * n // 4, (q + 1) * n // 4)
            f = np.concatenate([np.abs(r.f[s]).ravel() for r in rolls])
            v = np.concatenate([np.abs(r.v[s]).ravel() for r in rolls])
            con = np.mean([r.contact[s].mean() for r in rolls])
            high = np.mean([(r.active_set[s] > 0).mean() for r in rolls]) if rolls[0].active_set is not None else 0.0
            t = rolls[0].t[s]
            qs = (np.percentile(f, 50), np.percentile(f, 95), np.percentile(v, 50), np.percentile(v, 95))
            print(f"{scen:8s} {t[0]:4.2f}-{t[-1]:4.2f} s  {con:7.2f} " + " ".join(f"{x:8.4f}" for x in qs)
                  + f" {high:8.2f}")  # fmt: skip
    print(
        "(|f| in Nm after each scenario's dead zone, contact 6 Nm, hand 28 Nm; |v| in rad/s; contact: share of "
        "ticks touching the pole; in set 1: share of ticks a schedule spent in its set 1)"
    )


if __name__ == "__main__":
    main()
