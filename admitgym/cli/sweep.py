"""``admitgym sweep``: many tuning trials on Ray, each evaluated on held-out contexts, into one table."""

from __future__ import annotations

import argparse

COMMAND = "sweep"
HELP = "run a sweep of tuning trials (tuners, seeds, weights, contexts, budgets) on Ray"
DESCRIPTION = """\
Expand a sweep config (configs/sweep/*.yaml: a grid and distributions over tuners, seeds, reward weights,
context sets and budgets) into trials; run each trial (one `admitgym tune` run plus its evaluation on the
held-out contexts, exported as a profile) as a Ray task with the CPUs the config asks for; collect every
trial's settings, figures and profile path into OUT/results.csv, a row written as each trial finishes.

Without --address a local Ray instance sized to the machine is started and shut down at the end; with
--address (auto, or HOST:PORT of a running `ray start --head`) the sweep joins that cluster. A failed or
killed trial is reported, then retried or skipped as the config's `failures` section says. --resume runs
only the trials without a finished row. Ray is an optional extra: pip install 'admitgym[ray]'.

Examples:
  admitgym sweep --config configs/sweep/tiny.yaml --out runs/tiny
  admitgym sweep --config configs/sweep/map.yaml --address auto --resume
  admitgym report --sweep runs/tiny
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", required=True, metavar="PATH", help="the sweep config YAML (or a name in configs/sweep)")
    p.add_argument("--address", metavar="auto|HOST:PORT", help="join a running Ray cluster instead of a local one")
    p.add_argument("--out", metavar="DIR", help="the sweep directory (default runs/NAME)")
    p.add_argument("--resume", action="store_true", help="run only the trials that have no finished row")
    p.add_argument("--num-cpus", type=int, metavar="N", help="CPUs of the local Ray instance (default: all)")
    p.add_argument("--list", action="store_true", help="print the trials and exit, without Ray")


def run(args: argparse.Namespace) -> int:
    from agents.sweep import expand, load_sweep_config, run_sweep

    if args.list:
        specs = expand(load_sweep_config(args.config))
        for s in specs:
            print(f"{s['index']:4d} {s['trial_id']:28s} {s['settings']}")
        print(f"{len(specs)} trials")
        return 0
    summary = run_sweep(args.config, args.out, address=args.address, resume=args.resume, num_cpus=args.num_cpus)
    for f in summary["failed"]:
        print(f"failed: {f['trial_id']} after {f['attempts']} attempt(s): {f['error']}")
    return 1 if summary["failed"] else 0
