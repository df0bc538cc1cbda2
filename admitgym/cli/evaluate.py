"""``admitgym evaluate``: a profile against Table 1 and cN, on the same contexts and seeds."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

COMMAND = "evaluate"
HELP = "evaluate a profile against the paper's Table 1 and cN on the twin's scenarios"
DESCRIPTION = """\
Run each scenario in the twin with three controllers on the same contexts and noise seeds: the profile (cP
with its parameters), the paper (cP with Table 1) and cN (Table 1 with J = [-J, J]). Prints vibration (15 Hz
high-pass std of the motor torque, Nm; the measured estimate k_t c is in the JSON as vibration_measured),
responsiveness (RMS velocity error against the ideal admittance, rad/s), contact
losses and torque-cap violations, with the ratios to the paper, and writes them as JSON:
  {scenario: {"profile"|"paper"|"cN": {"vibration", "responsiveness", "contact_losses", "violations", ...}}}

Examples:
  admitgym evaluate --profile configs/profiles/ur3e-tuned.yaml
  admitgym evaluate --profile P.yaml --scenario contact --set servo.dead_time=0.012 --json -
  admitgym evaluate --profile P.yaml --contexts heldout --episodes 8
  admitgym evaluate --profile P.yaml --contexts heldout --episodes 64 --ray     (needs admitgym[ray])
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--profile", required=True, metavar="PATH", help="the profile YAML to evaluate")
    p.add_argument("--scenario", default="all", choices=["contact", "hand", "circle", "all"], help="default: all")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario value by its dotted key (as in `admitgym reproduce`)")  # fmt: skip
    p.add_argument("--calibration", metavar="PATH", help="a twin calibration of `admitgym identify` (servo values)")
    p.add_argument("--episodes", type=int, default=1, help="episodes per scenario (default 1)")
    p.add_argument("--contexts", default="default", choices=["default", "heldout", "extrapolate", "train"],
                   help="default: the scenario's own; heldout, extrapolate, train: drawn from that set")  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="seed of the noise and of the context draws (default 0)")
    p.add_argument("--json", metavar="PATH|-", help="write the results as JSON (- for stdout)")
    p.add_argument("--ray", action="store_true",
                   help="run the rollouts on Ray (local, or --address); results identical to local")  # fmt: skip
    p.add_argument("--address", metavar="auto|HOST:PORT", help="with --ray: join this Ray cluster")


def flat_overrides(items: list[str]) -> dict[str, str]:
    """``["key=value", ...]`` -> ``{key: value}`` (values parsed by the scenario loader); a bad item is an error."""
    from admitgym.errors import ConfigError

    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ConfigError(f"--set {item!r}: expected KEY=VALUE")
        out[key.strip()] = value.strip()
    return out


def run(args: argparse.Namespace) -> int:
    from admitgym import profile as prof
    from admitgym._version import code_version
    from admitgym.sim.scenario import load_scenario
    from agents.evaluation import evaluate, format_table, params_summary, plan_episodes

    profile = prof.load(args.profile)  # validated before any simulation
    from admitgym.sim.calibration import calibration_overrides

    overrides = {**calibration_overrides(getattr(args, "calibration", None)), **flat_overrides(args.overrides)}
    seed = int(overrides.pop("seed", args.seed))
    scenarios = ["contact", "hand", "circle"] if args.scenario == "all" else [args.scenario]
    for s in scenarios:  # bad keys and values are reported before anything runs
        load_scenario(s, overrides)
    plan = plan_episodes(scenarios, args.episodes, args.contexts, seed, overrides)
    out = sys.stderr if args.json == "-" else sys.stdout
    print(f"profile {args.profile}: {profile.variant}, {params_summary(profile.params.joint(0))}", file=out)
    if args.ray or args.address:
        from admitgym.distributed import ray_map

        with ray_map(args.address) as map_fn:
            results = evaluate(profile.params, plan, variant=profile.variant, progress=False, map_fn=map_fn)
    else:
        results = evaluate(profile.params, plan, variant=profile.variant, progress=out is sys.stdout)
    print(format_table(results), file=out)
    if args.json:
        doc = {
            **results,
            "settings": {
                "profile": str(args.profile), "scenarios": scenarios, "episodes": args.episodes,
                "contexts": args.contexts, "seed": seed, "overrides": {k: v for k, v in overrides.items()},
                "code_version": code_version(),
            },
        }  # fmt: skip
        text = json.dumps(doc, indent=2, default=str)
        if args.json == "-":
            print(text)
        else:
            Path(args.json).parent.mkdir(parents=True, exist_ok=True)
            Path(args.json).write_text(text + "\n")
            print(f"wrote {args.json}", file=out)
    return 0
