"""``admitgym export``: turn a tuning run into a profile file for the robot."""

from __future__ import annotations

import argparse
import datetime as dt
import json
from pathlib import Path
from typing import Any

COMMAND = "export"
HELP = "export the best limiter parameters of a tuning run as a profile YAML"
DESCRIPTION = """\
Read a run directory written by `admitgym train` or `admitgym tune` (run.json, best.json, and model.zip for
RL runs), take its best parameters, or, with --context and a trained policy, the policy's action for that
context, evaluate them once per scenario against Table 1 and cN, and write a versioned, human-readable
profile (schema version, robot, T, per-joint M B K V A J P H Js Jy, dead zone F, torque constants, A*,
provenance and the evaluation figures). The file is written atomically: an interrupted export leaves any
earlier file intact.

Context keys (--context KEY=VALUE): scenario (contact|hand|circle), dead_time (s), bandwidth_hz (Hz),
stiffness_class (soft|medium|stiff), pole_stiffness (N/m), payload (kg).

Examples:
  admitgym export --run runs/quick --out profiles/mine.yaml
  admitgym export --run runs/quick --out p.yaml --context dead_time=0.008 --context stiffness_class=stiff
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--run", required=True, metavar="DIR", help="a run directory of `admitgym train`/`tune`")
    p.add_argument("--out", required=True, metavar="PATH.yaml", help="where to write the profile")
    p.add_argument("--context", action="append", default=[], metavar="KEY=VALUE",
                   help="the context the profile is for (uses the trained policy when the run has one)")  # fmt: skip
    p.add_argument("--dead-zone", type=float, default=6.0, help="dead zone F of eq. (38) in Nm (default 6)")
    p.add_argument("--no-evaluate", action="store_true", help="skip the evaluation figures")


def _read_json(path: Path) -> dict[str, Any]:
    from admitgym.errors import AdmitgymError

    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise AdmitgymError(f"{path}: missing; is {path.parent} a run directory of `admitgym train`/`tune`?") from None
    except json.JSONDecodeError as exc:
        raise AdmitgymError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None


def parse_context(items: list[str]):
    """``["key=value", ...]`` -> a :class:`~admitgym.envs.context.Context` (defaults for the rest)."""
    import dataclasses

    import yaml

    from admitgym.envs.context import Context
    from admitgym.errors import ConfigError

    known = {f.name for f in dataclasses.fields(Context)}
    values: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition("=")
        key = key.strip()
        if not sep:
            raise ConfigError(f"--context {item!r}: expected KEY=VALUE")
        if key not in known:
            raise ConfigError(f"--context {key}: unknown context key (known: {sorted(known)})")
        values[key] = yaml.safe_load(raw)
    return Context(**values)


def run(args: argparse.Namespace) -> int:
    import hashlib

    import numpy as np

    from admitgym import profile as prof
    from admitgym._version import code_version
    from admitgym.control.params import LimiterParams
    from admitgym.envs.action import ActionMap
    from admitgym.errors import AdmitgymError

    run_dir = Path(args.run)
    if not run_dir.is_dir():
        raise AdmitgymError(f"--run {run_dir}: no such run directory")
    meta = _read_json(run_dir / "run.json")
    best = _read_json(run_dir / "best.json")
    context = parse_context(args.context) if args.context else None
    base = LimiterParams.paper()
    if context is not None and (run_dir / "model.zip").exists():
        from agents.sb3 import policy_action

        action = np.asarray(policy_action(run_dir, context.observation()), dtype=float)
        n = action.size // 4
        params = ActionMap().to_params(action, base, n)
        source = f"policy of {run_dir} at context {context.to_dict()}"
    else:
        if "params" not in best:
            raise AdmitgymError(f"{run_dir / 'best.json'}: has no 'params'")
        try:
            params = LimiterParams.from_mapping(best["params"])
        except ValueError as exc:
            raise AdmitgymError(f"{run_dir / 'best.json'}: params: {exc}") from None
        source = f"best parameters of {run_dir} ({best.get('method', meta.get('method', '?'))})"
    n = params.n_joints or 1
    joints = tuple(range(n)) if n > 1 else (0,)
    config = meta.get("config", {})
    config_hash = (
        meta.get("config_hash") or hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode()).hexdigest()
    )
    env_cfg = config.get("env", {}) if isinstance(config, dict) else {}
    evaluation: dict[str, Any] = {}
    profile = prof.Profile(
        params=params,
        joints=joints,
        dead_zone=(float(args.dead_zone),) * n,
        description=f"Tuned by admitgym: {source}.",
        provenance={
            "code_version": code_version(),
            "method": meta.get("method", best.get("method")),
            "run": str(run_dir),
            "config": config,
            "config_hash": config_hash,
            "scenario_set": {
                "scenarios": env_cfg.get("scenarios", ["contact", "hand"]),
                "context_set": env_cfg.get("context_set", "train"),
            },
            "seed": meta.get("seed"),
            "context": context.to_dict() if context is not None else None,
            "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
        },
    )
    if not args.no_evaluate:
        from agents.evaluation import evaluate, format_table, plan_episodes

        scen = ["contact", "hand"] if n == 1 else ["circle"]
        results = evaluate(params, plan_episodes(scen, 1, "default", 0), progress=True)
        print(format_table(results))
        evaluation = {"contexts": "default scenarios, seed 0", "results": results}
        profile = prof.Profile(**{**profile.__dict__, "evaluation": evaluation})
    path = prof.save(profile, args.out)
    print(f"wrote {path} ({source})")
    return 0
