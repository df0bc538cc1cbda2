"""What a switching rule could see: |f| (after the dead zone) and |v| (the commanded velocity) per phase of the
contact and hand scenarios, under Table 1, on held-out contexts. Prints the table quoted in
admitgym/control/schedule.py's docstring and docs/tuning.md.

    python scripts/switching_signals.py [--contexts 3] [--seed 0]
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
    args = ap.parse_args()
    grid = context_set(load_env_config(), "heldout").grid()
    rng = np.random.default_rng(args.seed)
    cols = ("|f| p50", "|f| p95", "|v| p50", "|v| p95")
    print(f"{'scenario':8s} {'phase':12s} {'contact':>7s} " + " ".join(f"{c:>8s}" for c in cols))
    for scen in ("contact", "hand"):
        ctxs = [c for c in grid if c.scenario == scen]
        pick = [ctxs[i] for i in rng.choice(len(ctxs), min(args.contexts, len(ctxs)), replace=False)]
        rolls = [rollout_metrics(c, LimiterParams.paper(), keep_rollout=True)["rollout"] for c in pick]
        n = min(len(r.t) for r in rolls)
        for q in range(4):
            s = slice(q * n // 4, (q + 1) * n // 4)
            f = np.concatenate([np.abs(r.f[s]).ravel() for r in rolls])
            v = np.concatenate([np.abs(r.v[s]).ravel() for r in rolls])
            con = np.mean([r.contact[s].mean() for r in rolls])
            t = rolls[0].t[s]
            print(f"{scen:8s} {t[0]:4.2f}-{t[-1]:4.2f} s  {con:7.2f} {np.percentile(f, 50):8.3f} "
                  f"{np.percentile(f, 95):8.3f} {np.percentile(v, 50):8.4f} {np.percentile(v, 95):8.4f}")  # fmt: skip
    print("(|f| in Nm after the 6 Nm dead zone, |v| in rad/s; contact: fraction of ticks touching the pole)")


if __name__ == "__main__":
    main()
