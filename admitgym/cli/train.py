"""``admitgym train``: train a PPO (default) or SAC tuning policy from a training config."""

from __future__ import annotations

import argparse
from pathlib import Path

COMMAND = "train"
HELP = "train a tuning policy (PPO or SAC) on the tuning environment, with checkpoints and resume"
DESCRIPTION = """\
Train a stable-baselines3 policy (PPO by default, `algo: sac` for SAC) that maps a robot's context (dead time,
servo bandwidth, stiffness class, payload, scenario) to jerk-limiter parameters (J, Js, Jy, H), on parallel
environments, with a progress bar, TensorBoard logs in OUT/tb and checkpoints every `checkpoint_every`
episodes in OUT/checkpoints. One simulated episode is one step. Writes run.json, history.csv (one row per
episode), best.json and model.zip into OUT.

--resume continues an interrupted run from its newest checkpoint to the config's total budget (at most one
checkpoint interval is lost) and appends to the history.

Examples:
  admitgym train --config configs/train/quick.yaml          # about 3 minutes on 2 cores
  admitgym train --config configs/train/full.yaml --out runs/full
  admitgym train --config configs/train/full.yaml --out runs/full --resume
  tensorboard --logdir runs/quick/tb
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", required=True, metavar="PATH.yaml", help="training config (configs/train/*.yaml)")
    p.add_argument("--out", metavar="DIR", help="run directory (default runs/<config stem>)")
    p.add_argument("--resume", action="store_true", help="continue from the newest checkpoint in OUT")
    p.add_argument(
        "--calibration", metavar="PATH", help="a twin calibration of `admitgym identify`: train on that servo"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    import agents

    cfg = agents.load_config(args.config, calibration=args.calibration)
    out = Path(args.out) if args.out else Path("runs") / Path(args.config).stem
    best = agents.tune(cfg["algo"], cfg, out, resume=args.resume, progress=not args.no_progress)
    p = best["params"]
    print(
        f"{cfg['algo']}: {best.get('num_timesteps')} training episodes, {best['budget']['total']} simulated in all; "
        f"selected policy's action at the nominal context J={p['J']:.0f} Js={p['Js']:.0f} Jy={p['Jy']:.0f} "
        f"H={p['H']:.0f}; mean reward {best['reward']:.3f} on the selection contexts (Table 1: "
        f"{best['table1_reward']:.3f})"
    )
    print(f"results: {out}/ (best.json, history.csv, model.zip; TensorBoard: {out}/tb)")
    return 0
