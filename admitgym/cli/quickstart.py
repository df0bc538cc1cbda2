"""``admitgym quickstart``: the main job on built-in defaults: tune, evaluate, export."""

from __future__ import annotations

import argparse
from pathlib import Path

COMMAND = "quickstart"
HELP = "run the whole flow on built-in defaults: train, export, evaluate, and print where the results are"
DESCRIPTION = """\
The main job on built-in defaults, in about five minutes on a 2-core laptop:
  1. train a tuning policy (PPO, configs/train/quick.yaml) in the MuJoCo twin;
  2. export its parameters as a profile (OUT/profile.yaml);
  3. evaluate the profile against the paper's Table 1 and cN on held-out contexts (OUT/evaluation.json);
  4. reproduce the paper's Experiment II (contact) with plots (OUT/reproduce/);
  5. plot the describing function of eq. (34) (OUT/describing_function_cP.png).
Results go to --out (default runs/quickstart).
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="runs/quickstart", help="output folder (default %(default)s)")
    p.add_argument("--config", default=None, help="training config (default configs/train/quick.yaml)")
    p.add_argument("--episodes", type=int, default=2, help="held-out evaluation episodes per scenario (default 2)")


def run(args: argparse.Namespace) -> int:
    from admitgym.cli import main as cli
    from admitgym.paths import CONFIG_DIR

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    config = args.config or str(CONFIG_DIR / "train" / "quick.yaml")
    steps = [
        ("train a tuning policy", ["train", "--config", config, "--out", str(out / "train")]),
        ("export the profile", ["export", "--run", str(out / "train"), "--out", str(out / "profile.yaml")]),
        (
            "evaluate on held-out contexts",
            [
                "evaluate",
                "--profile",
                str(out / "profile.yaml"),
                "--scenario",
                "all",
                "--contexts",
                "heldout",
                "--episodes",
                str(args.episodes),
                "--json",
                str(out / "evaluation.json"),
            ],
        ),
        (
            "reproduce Experiment II",
            [
                "reproduce",
                "--experiment",
                "contact",
                "--plots",
                str(out / "reproduce"),
                "--json",
                str(out / "reproduce" / "contact.json"),
            ],
        ),
        ("describing function", ["describe", "--out", str(out), "--omegas", "6.28,31.4,94.2"]),
    ]
    for i, (title, argv) in enumerate(steps, 1):
        print(f"\n== {i}/{len(steps)} {title}: admitgym {' '.join(argv)}", flush=True)
        rc = cli(argv)
        if rc:
            print(f"quickstart: step {i} ({title}) failed with status {rc}")
            return rc
    print("\n== results")
    for name, what in [
        ("train/", "the training run: history.csv, best.json, model.zip, TensorBoard logs (train/tb)"),
        ("profile.yaml", "the exported profile: deploy it with `admitgym run --profile ... --robot HOST`"),
        ("evaluation.json", "profile vs Table 1 vs cN on held-out contexts"),
        ("reproduce/", "Experiment II in the twin: tables and plots"),
        ("describing_function_cP.png", "the describing function of eq. (34)"),
    ]:
        print(f"  {out / name}: {what}")
    return 0
