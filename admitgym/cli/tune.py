"""``admitgym tune``: tune the jerk limiter with random search, CMA-ES, PPO, SAC or Optuna."""

from __future__ import annotations

import argparse
from pathlib import Path

COMMAND = "tune"
HELP = "tune (J, Js, Jy, H) with random search, CMA-ES, PPO, SAC or Optuna on the same budget"
DESCRIPTION = """\
Every method uses the same environment, the same reward and the same number of simulated episodes (for PPO
and SAC, one step per episode), every simulated episode counted (Table 1's reference rollouts and the
selection too), and one selection rule (agents/selection.py). One method writes its run directory into
OUT; a comma list (e.g. random,cmaes,ppo) runs each into OUT/<method>/. To compare tuners fairly (several
seeds, held-out contexts, intervals), use `admitgym compare`.

--method optuna runs a constrained multi-objective study (NSGA-II; agents/optuna_tuner.py) in an SQLite file
OUT/study.db (resumes when run again; --storage URL for a shared RDB; browse with `optuna-dashboard
sqlite:///OUT/study.db`, pip install admitgym[dashboard]) and writes its Pareto front with intervals as
OUT/front.csv and OUT/front.png; `admitgym export --run OUT --front-point K` or `--target "hand_lag<=1.1"`
picks a profile from it.

Examples:
  admitgym tune --method optuna --config configs/train/quick.yaml --out runs/optuna
  admitgym tune --method cmaes --episodes 600
  admitgym tune --method random,cmaes,ppo --config configs/train/quick.yaml --out runs/tune-three
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", required=True, help="random, cmaes, ppo, sac, or a comma list of them")
    p.add_argument(
        "--config", default="configs/train/quick.yaml", metavar="PATH.yaml", help="training config (%(default)s)"
    )
    p.add_argument("--episodes", type=int, help="simulated episodes per method (default: the config's)")
    p.add_argument("--seed", type=int, help="seed (default: the config's)")
    p.add_argument("--out", metavar="DIR", help="output directory (default runs/tune-<methods>)")
    p.add_argument("--resume", action="store_true", help="PPO/SAC: continue from the newest checkpoint")
    p.add_argument(
        "--calibration",
        metavar="PATH",
        help="a twin calibration of `admitgym identify`: tune on that servo (run.json records the file's sha256; "
        "`admitgym export` names it in the profile and evaluates on that twin)",
    )
    p.add_argument("--storage", metavar="URL", help="optuna: the study's storage (default sqlite:///OUT/study.db)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")


def run(args: argparse.Namespace) -> int:
    import agents
    from admitgym.errors import ConfigError

    methods = [m.strip() for m in args.method.split(",") if m.strip()]
    bad = [m for m in methods if m not in agents.METHODS]
    if not methods or bad:
        raise ConfigError(f"--method: {bad or args.method!r} not among {list(agents.METHODS)}")
    if len(set(methods)) != len(methods):
        raise ConfigError(f"--method: {args.method!r} names a method twice")
    cfg = agents.load_config(args.config, calibration=args.calibration)
    out = Path(args.out) if args.out else Path("runs") / f"tune-{'-'.join(methods)}"
    for m in methods:
        d = out / m if len(methods) > 1 else out
        best = agents.tune(
            m, cfg, d, args.episodes, args.seed, resume=args.resume, progress=not args.no_progress,
            storage=args.storage,
        )  # fmt: skip
        p = best["params"]

        def fmt(v):  # one number, or one per joint
            return f"{v:.0f}" if isinstance(v, (int, float)) else "[" + ", ".join(f"{x:.0f}" for x in v) + "]"

        print(
            f"{m}: best J={fmt(p['J'])} Js={fmt(p['Js'])} Jy={fmt(p['Jy'])} H={fmt(p['H'])}, "
            f"reward {best['reward']:.3f} -> {d}/best.json"
        )
        if m == "optuna":
            print(
                f"optuna: Pareto front ({best['n_trials']} trials; intervals on the study's training contexts, not "
                f"held out) -> {d}/front.csv, {d}/front.png; study {d}/study.db"
            )
    return 0
