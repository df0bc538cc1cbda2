"""``admitgym compare``: every tuner x several seeds at the same budget, re-scored on held-out contexts."""

from __future__ import annotations

import argparse
from pathlib import Path

COMMAND = "compare"
HELP = "compare the tuners (PPO, SAC, random, CMA-ES, Optuna) x seeds at one budget on held-out contexts"
DESCRIPTION = """\
For each tuner and seed of the config: run the tuner on the config's training section with the same budget
of simulated episodes (every episode counted: training, Table 1's reference rollouts, the selection), take
its result by the one selection rule (agents/selection.py: its top candidates re-scored on the same training
contexts, the best by mean reward), and score it on the held-out grid (contact and hand contexts x
replicates) against Table 1 and cN on the same episodes, with 95 % bootstrap intervals. PPO and SAC, being
context-conditioned policies, are scored with their own action on each held-out context.

Writes OUT/comparison.json (config, code version, every figure with its interval, each run's budget split
search/references/selection, admitgym.evaluation.verdict's TUNED / NOT TUNED per result for the contact, hand and mixed
uses, the per-context log ratios and the paired differences), OUT/comparison.md (the table with the budget
split and the mixed verdict per run, the rows over seeds with the search share and the TUNED seeds per use,
the paired per-context differences between tuners with 95 % bootstrap intervals over contexts, and the
verdict: a tuner is better on a figure only if its paired interval against every other tuner lies below 0)
and OUT/comparison.png. Each (tuner,
seed) runs in OUT/runs/TUNER-SEED/; a finished one (its result.json) is not run again, so an interrupted
comparison resumes where it stopped; results and cached rollouts are keyed by the code version and the
evaluation settings, so those of older code are never reused. Held-out rollouts run in --workers
processes, each distinct rollout once (Table 1's and cN's are shared by every tuner).

Examples:
  admitgym compare --config configs/train/compare.yaml
  admitgym compare --config configs/train/compare.yaml --tuners cmaes,optuna --seeds 0 --out runs/cmp-small
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--config", default="configs/train/compare.yaml", metavar="PATH.yaml", help="comparison config (%(default)s)"
    )
    p.add_argument("--out", default="runs/compare", metavar="DIR", help="output directory (%(default)s)")
    p.add_argument("--tuners", metavar="LIST", help="comma list replacing the config's tuners (e.g. cmaes,optuna)")
    p.add_argument("--seeds", metavar="LIST", help="comma list of seeds replacing the config's (e.g. 0,1)")
    p.add_argument("--budget", type=int, help="simulated episodes per (tuner, seed), replacing the config's")
    p.add_argument("--contexts", type=int, help="held-out contexts per scenario drawn (default: the whole grid)")
    p.add_argument("--workers", type=int, help="worker processes for the held-out rollouts (default: the config's)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def _list(text: str, flag: str, cast=str) -> list:
    from admitgym.errors import ConfigError

    items = [t.strip() for t in text.split(",") if t.strip()]
    try:
        return [cast(t) for t in items] if items else []
    except ValueError:
        raise ConfigError(f"{flag} {text!r}: expected a comma list") from None


def run(args: argparse.Namespace) -> int:
    from admitgym.paths import resolve_config
    from admitgym.studies.compare import load_compare_config, run_compare
    from admitgym.yamlfile import read_yaml

    data = dict(read_yaml(resolve_config(args.config, "train"), "compare config") or {})
    if args.tuners:
        data["tuners"] = _list(args.tuners, "--tuners")
    if args.seeds:
        data["seeds"] = _list(args.seeds, "--seeds", int)
    if args.budget is not None:
        data["budget"] = args.budget
    if args.workers is not None:
        data["workers"] = args.workers
    if args.contexts is not None:
        data["heldout"] = {**(data.get("heldout") or {}), "contexts": args.contexts}
    cfg = load_compare_config(data)
    out = Path(args.out)
    run_compare(cfg, out, progress=not args.no_progress)
    print((out / "comparison.md").read_text())
    print(f"-> {out}/comparison.json, {out}/comparison.md, {out}/comparison.png")
    return 0
