"""``admitgym sweep``: many tuning trials on Ray, each evaluated on held-out contexts, into one table."""

from __future__ import annotations

import argparse

COMMAND = "sweep"
HELP = "run a sweep of tuning trials (tuners, seeds, weights, contexts, budgets) on Ray Tune"
DESCRIPTION = """\
Run a sweep config (configs/sweep/*.yaml: a grid and distributions over tuners, seeds, reward weights,
context sets and budgets, or an Optuna search over distributions) with Ray Tune: each trial (one `admitgym
tune` run plus its evaluation on the held-out contexts, exported as a profile) gets the CPUs the config asks
for; OUT is Tune's experiment directory, and OUT/results.csv holds every trial's settings, figures and paths.

Without --address a local Ray instance sized to the machine is started and shut down at the end; with
--address (auto, or HOST:PORT of a running `ray start --head`) the sweep joins that cluster. A failed or
killed trial is reported, then retried (failures.max_retries) or recorded as failed. --resume restores an
interrupted sweep (Tuner.restore): unfinished and failed trials run again. Ray Tune is an optional extra:
pip install 'admitgym[ray]'.

Examples:
  admitgym sweep --config configs/sweep/tiny.yaml --out runs/tiny
  admitgym sweep --config configs/sweep/map.yaml --address auto --resume
  admitgym report --sweep runs/tiny
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", required=True, metavar="PATH", help="the sweep config YAML (or a name in configs/sweep)")
    p.add_argument("--address", metavar="auto|HOST:PORT", help="join a running Ray cluster instead of a local one")
    p.add_argument("--out", metavar="DIR", help="the sweep directory (default runs/NAME)")
    p.add_argument("--resume", action="store_true", help="complete an interrupted sweep in OUT (Tuner.restore)")
    p.add_argument("--num-cpus", type=int, metavar="N", help="CPUs of the local Ray instance (default: all)")
    p.add_argument("--list", action="store_true", help="print the trials and exit, without Ray")


def run(args: argparse.Namespace) -> int:
    from admitgym.studies.sweep import grid_points, load_sweep_config, run_sweep

    if args.list:
        sweep = load_sweep_config(args.config)
        points = grid_points(sweep)
        for i, point in enumerate(points):
            print(f"{i:4d} {point}")
        space, n = sweep["sample"]["space"], max(1, sweep["sample"]["n"])
        if sweep["search"] == "optuna":
            print(f"Optuna: {sweep['num_samples']} trials over {space} ({sweep['mode']} {sweep['metric']})")
        else:
            draws = f" ({n} draws of {space} per point)" if space else ""
            print(f"{len(points) * (n if space else 1)} trials{draws}")
        return 0
    summary = run_sweep(args.config, args.out, address=args.address, resume=args.resume, num_cpus=args.num_cpus)
    for f in summary["failed"]:
        print(f"failed: {f['trial_id']} after {f['attempts']} attempt(s): {f['error']}")
    if any(f["error"].startswith("not finished") for f in summary["failed"]):
        print(f"the sweep was interrupted: run it again with --resume --out {summary['out']} to complete it")
    return 1 if summary["failed"] else 0
