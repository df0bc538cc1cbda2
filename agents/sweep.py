"""Sweeps: many tuning trials (tuner x seed x reward weights x context x budget), each evaluated on held-out contexts.

A sweep config (``configs/sweep/*.yaml``)::

    name: tiny
    train: {episodes: 4, env: {scenarios: [contact]}}   # the base training config (or a path to one)
    grid:                      # every combination; a list of such mappings gives their union
      method: [random, cmaes]  # tuner (agents.tune): random | cmaes | ppo | sac
      num_cpus: [1]            # CPUs of the trial's Ray task (default: resources.num_cpus)
      seed: {range: [0, 2]}    # a list, or {range: [start, stop]} (stop excluded)
      env.weights.vibration: [1.0, 2.0]   # any dotted key of the training config
      context.dead_time: [0.004]          # restrict the training contexts to one value (dead_time,
                                          # bandwidth_hz, stiffness_class, payload)
    sample:                    # optional distributions, drawn n times for every grid combination
      n: 0
      seed: 0
      space: {cmaes.sigma0: {loguniform: [0.1, 0.5]}}   # uniform | loguniform | randint [lo, hi] | choice [...]
    evaluation:                # the held-out evaluation of each trial's best parameters (agents.evaluation)
      scenarios: null          # null: the training scenarios
      episodes: 4
      contexts: heldout
      seed: 1000
      overrides: {}            # dotted scenario overrides applied to every evaluation episode
    resources: {num_cpus: null}  # CPUs per trial (a Ray task's num_cpus); null: the trial's n_envs (the tuners
                                 # step n_envs environments in parallel); a grid key num_cpus overrides it
    failures: {max_retries: 1, on_failure: skip}   # skip: record the failure and go on; stop: end the sweep
    testing: {crash_first_attempt: []}             # tests only: trial indices whose worker dies (after tuning,
                                                   # before the evaluation) on their first attempt

The sweep directory holds ``sweep.json`` (the config and the trial list), ``results.csv`` (one row per trial,
appended as each finishes: :func:`columns`), and ``trials/<trial_id>/`` with the tuning run (run.json,
history.csv, best.json), ``profile.yaml`` (the best parameters, loadable with :func:`admitgym.profile.load`) and
``result.json``. A trial is done when it has an ``ok`` row; ``--resume`` runs only the others.
"""

from __future__ import annotations

import copy
import csv
import hashlib
import itertools
import json
import math
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from admitgym.errors import ConfigError
from admitgym.paths import config_dir, resolve_config
from admitgym.yamlfile import read_yaml

SWEEP_CONFIG_DIR = config_dir("sweep")
CONTEXT_KEYS = ("dead_time", "bandwidth_hz", "stiffness_class", "payload")
RESULTS = "results.csv"

SWEEP_DEFAULTS: dict[str, Any] = {
    "name": None,
    "train": {},
    "grid": {},
    "sample": {"n": 0, "seed": 0, "space": {}},
    "evaluation": {"scenarios": None, "episodes": 4, "contexts": "heldout", "seed": 1000, "overrides": {}},
    "resources": {"num_cpus": None},
    "failures": {"max_retries": 1, "on_failure": "skip"},
    "testing": {"crash_first_attempt": []},
}

SETTING_COLUMNS = (
    "trial_id", "index", "method", "seed", "episodes", "context_set",
    "w_vibration", "w_responsiveness", "w_contact_loss", "w_violation",
)  # fmt: skip
FIGURE_COLUMNS = (
    "status", "attempts", "error", "wall_s", "train_reward", "train_vibration_ratio", "train_responsiveness_ratio",
    "J", "Js", "Jy", "H", "J_over_A", "Js_over_J", "Jy_over_J", "H_P",
)  # fmt: skip
SCENARIO_FIGURES = (
    "vibration", "responsiveness", "ratio_vibration", "ratio_responsiveness", "contact_losses", "violations",
    "paper_contact_losses", "cN_ratio_vibration", "cN_ratio_responsiveness", "cN_contact_losses",
)  # fmt: skip
TAIL_COLUMNS = (
    "heldout_ratio_vibration", "heldout_ratio_responsiveness", "heldout_contact_losses", "eval_episodes",
    "profile", "run_dir",
)  # fmt: skip


# -- config -------------------------------------------------------------------------------------------
def _merge(defaults: Mapping[str, Any], data: Mapping[str, Any], where: str = "") -> dict[str, Any]:
    out = copy.deepcopy(dict(defaults))
    for key, value in data.items():
        if key not in defaults:
            raise ConfigError(f"sweep config: unknown key {where + key!r} (known: {sorted(defaults)})")
        sub = defaults[key]
        if isinstance(sub, Mapping) and sub and key not in ("train", "grid"):
            if value is None:
                value = {}
            if not isinstance(value, Mapping):
                raise ConfigError(f"sweep config: {where + key} must be a mapping, got {value!r}")
            out[key] = _merge(sub, value, f"{where}{key}.")
        else:
            out[key] = value
    return out


def load_sweep_config(path: str | Path | Mapping[str, Any]) -> dict[str, Any]:
    """Read and validate a sweep config (a YAML path, a name in configs/sweep, or a mapping), defaults filled in."""
    where = "sweep config"
    if isinstance(path, Mapping):
        data = dict(path)
    else:
        p = resolve_config(path, "sweep")  # a path, a bare name (tiny, map), or configs/sweep/... from anywhere
        data = read_yaml(p, "sweep config")
        where = str(p)
        if not isinstance(data, Mapping):
            raise ConfigError(f"{p}: must be a YAML mapping")
        data = dict(data)
        data.setdefault("name", p.stem)
    try:
        cfg = _merge(SWEEP_DEFAULTS, data)
        _validate(cfg)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    return cfg


def _validate(cfg: dict[str, Any]) -> None:
    grids = cfg["grid"] if isinstance(cfg["grid"], list) else [cfg["grid"]]
    for g in grids:
        if not isinstance(g, Mapping):
            raise ConfigError(f"grid must be a mapping of keys to lists (or a list of such), got {g!r}")
    if not isinstance(cfg["train"], (Mapping, str)):
        raise ConfigError("train must be a training config mapping or a path to one")
    n = cfg["sample"]["n"]
    if isinstance(n, bool) or not isinstance(n, int) or n < 0:
        raise ConfigError(f"sample.n must be an integer >= 0, got {n!r}")
    if not isinstance(cfg["sample"]["space"], Mapping):
        raise ConfigError("sample.space must map dotted keys to distributions")
    ev = cfg["evaluation"]
    if ev["contexts"] not in ("default", "heldout", "extrapolate", "train"):
        raise ConfigError(f"evaluation.contexts must be default, heldout or train, got {ev['contexts']!r}")
    if isinstance(ev["episodes"], bool) or not isinstance(ev["episodes"], int) or ev["episodes"] < 0:
        raise ConfigError(f"evaluation.episodes must be an integer >= 0 (0: no evaluation), got {ev['episodes']!r}")
    if not isinstance(ev["overrides"] or {}, Mapping):
        raise ConfigError("evaluation.overrides must map dotted scenario keys to values")
    c = cfg["resources"]["num_cpus"]
    if c is not None and (isinstance(c, bool) or not isinstance(c, (int, float)) or c <= 0):
        raise ConfigError(f"resources.num_cpus must be a number > 0 (or null: the trial's n_envs), got {c!r}")
    r = cfg["failures"]["max_retries"]
    if isinstance(r, bool) or not isinstance(r, int) or r < 0:
        raise ConfigError(f"failures.max_retries must be an integer >= 0, got {r!r}")
    if cfg["failures"]["on_failure"] not in ("skip", "stop"):
        raise ConfigError(f"failures.on_failure must be skip or stop, got {cfg['failures']['on_failure']!r}")
    if not isinstance(cfg["testing"]["crash_first_attempt"], list):
        raise ConfigError("testing.crash_first_attempt must be a list of trial indices")


def _values(key: str, v: Any) -> list[Any]:
    if isinstance(v, Mapping) and set(v) == {"range"}:
        lo, hi = v["range"]
        return list(range(int(lo), int(hi)))
    if not isinstance(v, list) or not v:
        raise ConfigError(f"grid.{key}: must be a non-empty list or {{range: [start, stop]}}, got {v!r}")
    return list(v)


def _draw(key: str, dist: Any, rng: np.random.Generator) -> Any:
    if not isinstance(dist, Mapping) or len(dist) != 1:
        raise ConfigError(f"sample.space.{key}: must be one of {{uniform|loguniform|randint|choice: ...}}")
    ((kind, arg),) = dist.items()
    if kind == "choice":
        return arg[int(rng.integers(len(arg)))]
    lo, hi = arg
    if kind == "uniform":
        return float(rng.uniform(lo, hi))
    if kind == "loguniform":
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    if kind == "randint":
        return int(rng.integers(int(lo), int(hi) + 1))
    raise ConfigError(f"sample.space.{key}: unknown distribution {kind!r}")


def _set(cfg: dict[str, Any], key: str, value: Any) -> None:
    parts = key.split(".")
    node = cfg
    for i, part in enumerate(parts[:-1]):
        nxt = node.get(part)
        if nxt is None:
            nxt = node[part] = {}
        if not isinstance(nxt, dict):
            raise ConfigError(f"grid key {key!r}: {'.'.join(parts[: i + 1])} is not a mapping")
        node = nxt
    node[parts[-1]] = copy.deepcopy(value)


def _sha(data: Any) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":"), default=str).encode()).hexdigest()


def _env_config_text(cfg: dict[str, Any], restrict: dict[str, Any]) -> str:
    """The environment config of a trial whose training contexts are restricted to one value per key."""
    from admitgym.envs.context import load_env_config

    env = load_env_config(cfg["env"]["config"])
    name = cfg["env"]["context_set"]
    sets = copy.deepcopy(env["contexts"])
    cs = sets[name]
    for k, v in restrict.items():
        if k == "stiffness_class":
            if v not in cs["stiffness_class"]:
                raise ConfigError(f"context.stiffness_class: {v!r} is not a class of contexts.{name}")
            cs["stiffness_class"] = {v: cs["stiffness_class"][v]}
        else:
            cs[k] = [float(v)]
    return yaml.safe_dump({**env, "contexts": sets}, sort_keys=False)


def expand(sweep: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The trial specs of a sweep config, in a fixed order; each has a stable ``trial_id`` from its settings."""
    from agents.common import METHODS, load_config, validate_config

    base = load_config(sweep["train"] or None) if isinstance(sweep["train"], str) else sweep["train"] or {}
    base = validate_config(base)
    grids = sweep["grid"] if isinstance(sweep["grid"], list) else [sweep["grid"]]
    space = dict(sweep["sample"]["space"] or {})
    n_samples = max(1, int(sweep["sample"]["n"])) if space else 1
    rng = np.random.default_rng(int(sweep["sample"]["seed"]))
    ev = dict(sweep["evaluation"])
    specs: list[dict[str, Any]] = []
    seen: dict[str, int] = {}
    for grid in grids:
        keys = list(grid)
        axes = [_values(k, grid[k]) for k in keys]
        for combo in itertools.product(*axes):
            for _ in range(n_samples):
                settings = dict(zip(keys, combo))
                settings.update({k: _draw(k, d, rng) for k, d in space.items()})
                method = settings.get("method", "random")
                if method not in METHODS:
                    raise ConfigError(f"grid.method: {method!r} is not one of {list(METHODS)}")
                cfg = copy.deepcopy(base)
                restrict: dict[str, Any] = {}
                for k, v in settings.items():
                    if k in ("method", "num_cpus"):
                        continue
                    if k.startswith("context."):
                        ck = k.split(".", 1)[1]
                        if ck not in CONTEXT_KEYS:
                            raise ConfigError(f"grid key {k!r}: context keys are {list(CONTEXT_KEYS)}")
                        restrict[ck] = v
                    else:
                        _set(cfg, k, v)
                if method in ("ppo", "sac"):
                    cfg["algo"] = method
                try:
                    cfg = validate_config(cfg)
                except ConfigError as exc:
                    raise ConfigError(f"trial {settings}: {exc}") from None
                env_text = _env_config_text(cfg, restrict) if restrict else None
                scen = ev["scenarios"] or cfg["env"]["scenarios"] or ["contact", "hand"]
                sha = _sha({"method": method, "config": cfg, "env": env_text, "evaluation": ev})[:8]
                tid = f"{method}-s{cfg['seed']}-{sha}"
                if tid in seen:  # the same settings twice (e.g. a repeated draw): keep both, distinctly
                    seen[tid] += 1
                    tid = f"{tid}-{seen[tid]}"
                else:
                    seen[tid] = 0
                specs.append(
                    {
                        "trial_id": tid,
                        "index": len(specs),
                        "method": method,
                        "settings": settings,
                        "config": cfg,
                        "env_config": env_text,
                        "evaluation": {**ev, "scenarios": list(scen)},
                        "crash_on_attempt": 0,
                        "num_cpus": float(settings.get("num_cpus") or sweep["resources"]["num_cpus"] or cfg["n_envs"]),
                    }
                )
    crash = set(sweep["testing"]["crash_first_attempt"] or [])
    for s in specs:
        if s["index"] in crash:
            s["crash_on_attempt"] = 1
    return specs


# -- the table ----------------------------------------------------------------------------------------
def columns(specs: list[dict[str, Any]]) -> list[str]:
    """The results table's columns: settings, every varied key, figures per evaluated scenario, paths."""
    axis = []
    for s in specs:
        for k in s["settings"]:
            if k not in axis and k not in ("method", "seed", "episodes"):
                axis.append(k)
    scen: list[str] = []
    for s in specs:
        for x in s["evaluation"]["scenarios"]:
            if x not in scen:
                scen.append(x)
    per = [f"{x}_{f}" for x in scen for f in SCENARIO_FIGURES]
    return [*SETTING_COLUMNS, *axis, *FIGURE_COLUMNS, *per, *TAIL_COLUMNS]


def _cell(v: Any) -> Any:
    if isinstance(v, (dict, list, tuple)):
        return json.dumps(v, sort_keys=True)
    if v is None:
        return ""
    return v


def settings_row(spec: dict[str, Any]) -> dict[str, Any]:
    cfg = spec["config"]
    w = {"vibration": 1.0, "responsiveness": 1.0, "contact_loss": 1.0, "violation": 1.0}
    w.update(cfg["env"]["weights"] or {})
    row = {
        "trial_id": spec["trial_id"],
        "index": spec["index"],
        "method": spec["method"],
        "seed": cfg["seed"],
        "episodes": cfg["episodes"],
        "context_set": cfg["env"]["context_set"],
        **{f"w_{k}": float(w[k]) for k in ("vibration", "responsiveness", "contact_loss", "violation")},
    }
    for k, v in spec["settings"].items():
        if k not in row:
            row[k] = v
    return row


def read_results(out: Path) -> list[dict[str, str]]:
    """The rows of a sweep's results.csv (strings; a half-written last line is dropped)."""
    path = Path(out) / RESULTS
    if not path.exists():
        return []
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        n = len(reader.fieldnames or [])
        return [r for r in reader if r.get("trial_id") and None not in r and None not in r.values() and len(r) == n]


def load_results(out: Path) -> list[dict[str, Any]]:
    """The rows of results.csv with numbers converted (empty cells become None)."""
    rows = []
    for r in read_results(out):
        d: dict[str, Any] = {}
        for k, v in r.items():
            if v == "":
                d[k] = None
                continue
            try:
                d[k] = int(v) if v.lstrip("-").isdigit() else float(v)
            except ValueError:
                d[k] = v
        rows.append(d)
    return rows


class ResultsTable:
    """results.csv: rows appended (and flushed, fsynced) as trials finish; rewritten in trial order at the end."""

    def __init__(self, out: Path, cols: list[str], keep: list[dict[str, str]]) -> None:
        self.path = Path(out) / RESULTS
        self.cols = list(cols)
        for r in keep:  # columns of older rows (an earlier version of the config) are kept
            for k in r:
                if k not in self.cols:
                    self.cols.append(k)
        self.rows: dict[str, dict[str, Any]] = {r["trial_id"]: r for r in keep}
        self._rewrite(self.rows.values())
        self._fh = self.path.open("a", newline="")
        self._w = csv.DictWriter(self._fh, fieldnames=self.cols, extrasaction="ignore")

    def _rewrite(self, rows) -> None:
        tmp = self.path.with_suffix(".csv.tmp")
        with tmp.open("w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=self.cols, extrasaction="ignore")
            w.writeheader()
            for r in sorted(rows, key=lambda r: int(r.get("index") or 0)):
                w.writerow({k: _cell(r.get(k)) for k in self.cols})
        os.replace(tmp, self.path)

    def add(self, row: dict[str, Any]) -> None:
        self.rows[row["trial_id"]] = row
        self._w.writerow({k: _cell(row.get(k)) for k in self.cols})
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def close(self) -> None:
        self._fh.close()
        self._rewrite(self.rows.values())  # one row per trial (a retried-then-ok trial replaces its failure)


# -- one trial (runs in a Ray worker) -----------------------------------------------------------------
def _figures(results: Mapping[str, Any], scenarios: list[str]) -> dict[str, Any]:
    row: dict[str, Any] = {}
    rv, rr, losses, n = [], [], 0, 0
    for s in scenarios:
        r = results[s]
        p, c = r["profile"], r["cN"]
        row.update(
            {
                f"{s}_vibration": p["vibration"],
                f"{s}_responsiveness": p["responsiveness"],
                f"{s}_ratio_vibration": p["ratio_vibration"],
                f"{s}_ratio_responsiveness": p["ratio_responsiveness"],
                f"{s}_contact_losses": p["contact_losses"],
                f"{s}_violations": p["violations"],
                f"{s}_paper_contact_losses": r["paper"]["contact_losses"],
                f"{s}_cN_ratio_vibration": c["ratio_vibration"],
                f"{s}_cN_ratio_responsiveness": c["ratio_responsiveness"],
                f"{s}_cN_contact_losses": c["contact_losses"],
            }
        )
        rv.append(p["ratio_vibration"])
        rr.append(p["ratio_responsiveness"])
        losses += int(p["contact_losses"])
        n += int(p["episodes"])
    row["heldout_ratio_vibration"] = float(np.mean(rv))
    row["heldout_ratio_responsiveness"] = float(np.mean(rr))
    row["heldout_contact_losses"] = losses
    row["eval_episodes"] = n
    return row


def run_trial(spec: dict[str, Any], attempt: int = 1) -> dict[str, Any]:
    """Tune, evaluate on the held-out contexts and export a profile, in a temporary directory.

    Returns ``{"row": figures, "files": {relative path: bytes}}``; the driver writes the files into the trial's
    directory, so a worker on another machine needs no shared file system.
    """
    import agents
    from admitgym import profile as prof
    from admitgym._version import code_version
    from admitgym.control.params import LimiterParams
    from agents.evaluation import evaluate, plan_episodes

    t0 = time.perf_counter()
    tmp = Path(tempfile.mkdtemp(prefix="admitgym-trial-"))
    try:
        cfg = copy.deepcopy(spec["config"])
        if spec.get("env_config"):
            env_path = tmp / "env.yaml"
            env_path.write_text(spec["env_config"])
            cfg["env"]["config"] = str(env_path)
        run_dir = tmp / "run"
        best = agents.tune(spec["method"], cfg, run_dir, progress=False)
        if spec.get("crash_on_attempt") == attempt:  # tests only: the worker dies mid-trial, as if killed
            shutil.rmtree(tmp, ignore_errors=True)
            os._exit(17)
        params = LimiterParams.from_mapping(best["params"])
        ev = spec["evaluation"]
        row: dict[str, Any] = {
            "train_reward": best.get("reward"),
            "train_vibration_ratio": best.get("vibration_ratio"),
            "train_responsiveness_ratio": best.get("responsiveness_ratio"),
        }
        d = params.to_dict()
        row.update({k: float(d[k]) for k in ("J", "Js", "Jy", "H")})
        row.update(
            J_over_A=d["J"] / d["A"], Js_over_J=d["Js"] / d["J"], Jy_over_J=d["Jy"] / d["J"], H_P=d["H"] * d["P"]
        )
        evaluation: dict[str, Any] = {}
        if ev["episodes"] > 0:
            plan = plan_episodes(
                ev["scenarios"], ev["episodes"], ev["contexts"], int(ev["seed"]), ev.get("overrides") or {}
            )
            results = evaluate(params, plan, progress=False)
            row.update(_figures(results, ev["scenarios"]))
            evaluation = {
                "contexts": f"{ev['contexts']}, {ev['episodes']} per scenario, seed {ev['seed']}",
                "overrides": ev.get("overrides") or {},
                "results": results,
            }
        meta = json.loads((run_dir / "run.json").read_text())
        profile = prof.Profile(
            params=params,
            description=f"Tuned by admitgym sweep trial {spec['trial_id']} ({spec['method']}).",
            provenance={
                "code_version": code_version(),
                "method": spec["method"],
                "trial": spec["trial_id"],
                "settings": spec["settings"],
                "config": cfg,
                "config_hash": meta.get("config_hash"),
                "scenario_set": {
                    "scenarios": cfg["env"]["scenarios"] or ["contact", "hand"],
                    "context_set": cfg["env"]["context_set"],
                },
                "seed": cfg["seed"],
                "date": meta.get("finished"),
            },
            evaluation=evaluation,
        )
        prof.save(profile, tmp / "profile.yaml")
        row["wall_s"] = round(time.perf_counter() - t0, 3)
        files = {}
        for p in sorted(tmp.rglob("*")):
            rel = p.relative_to(tmp)
            if p.is_file() and rel.parts[:2] not in (("run", "checkpoints"), ("run", "tb")):
                files[str(rel)] = p.read_bytes()
        return {"row": row, "files": files}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


# -- the sweep ----------------------------------------------------------------------------------------
def _write_files(trial_dir: Path, files: Mapping[str, bytes]) -> None:
    for rel, data in files.items():
        path = trial_dir / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(data)
        os.replace(tmp, path)


def run_sweep(
    config: str | Path | Mapping[str, Any],
    out: str | Path | None = None,
    address: str | None = None,
    resume: bool = False,
    num_cpus: int | None = None,
    log: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Run a sweep on Ray (local instance, or the cluster at ``address``); return a summary.

    Returns ``{"out", "trials", "ran", "ok", "failed", "skipped_done", "wall_s", "table"}``; ``failed`` lists
    ``{"trial_id", "attempts", "error"}`` of the trials that failed on every attempt.
    """
    from admitgym import distributed

    sweep = load_sweep_config(config)
    specs = expand(sweep)
    out = Path(out or Path("runs") / (sweep["name"] or "sweep"))
    if not resume and read_results(out):
        from admitgym.errors import AdmitgymError

        raise AdmitgymError(f"{out}: holds a sweep already; pass --resume to complete it, or choose another --out")
    distributed.require_ray()
    if address:
        distributed.check_reachable(address)  # before anything is written
    out.mkdir(parents=True, exist_ok=True)
    (out / "trials").mkdir(exist_ok=True)
    meta = {"config": sweep, "trials": [{k: s[k] for k in ("trial_id", "index", "method", "settings")} for s in specs]}
    tmp = out / "sweep.json.tmp"
    tmp.write_text(json.dumps(meta, indent=2, default=str) + "\n")
    os.replace(tmp, out / "sweep.json")

    current = {s["trial_id"] for s in specs}
    old = read_results(out) if resume else []
    keep = [r for r in old if r.get("status") == "ok" and r["trial_id"] in current]
    keep += [r for r in old if r["trial_id"] not in current]  # rows of trials no longer in the config stay
    done = {r["trial_id"] for r in keep}
    todo = [s for s in specs if s["trial_id"] not in done]
    table = ResultsTable(out, columns(specs), keep)
    failed: list[dict[str, Any]] = []
    ok = 0
    t0 = time.perf_counter()
    log(f"sweep {sweep['name']}: {len(specs)} trials, {len(specs) - len(todo)} done, {len(todo)} to run -> {out}")

    def on_result(spec: dict[str, Any], result: dict[str, Any], attempt: int) -> None:
        nonlocal ok
        trial_dir = out / "trials" / spec["trial_id"]
        _write_files(trial_dir, result["files"])
        row = {**settings_row(spec), **result["row"], "status": "ok", "attempts": attempt, "error": ""}
        row["profile"] = str((trial_dir / "profile.yaml").relative_to(out))
        row["run_dir"] = str((trial_dir / "run").relative_to(out))
        (trial_dir / "result.json").write_text(json.dumps(row, indent=2, default=str) + "\n")
        table.add(row)
        ok += 1
        hv = row.get("heldout_ratio_vibration")
        hr = row.get("heldout_ratio_responsiveness")
        fig = f"held-out vibration x{hv:.3f}, responsiveness x{hr:.3f}" if hv is not None else "no evaluation"
        log(f"  [{ok + len(failed)}/{len(todo)}] {spec['trial_id']}: ok ({fig}, {row['wall_s']:.1f} s)")

    def on_failure(spec: dict[str, Any], reason: str, attempt: int, final: bool) -> bool:
        policy = sweep["failures"]["on_failure"]
        if not final:
            log(f"  {spec['trial_id']}: attempt {attempt} failed ({reason}); retrying")
            return True
        log(f"  {spec['trial_id']}: failed after {attempt} attempt(s) ({reason}); {policy}")
        failed.append({"trial_id": spec["trial_id"], "attempts": attempt, "error": reason})
        table.add({**settings_row(spec), "status": "failed", "attempts": attempt, "error": reason})
        return policy == "skip"

    try:
        if todo:
            with distributed.session(address, num_cpus) as info:
                per = ", ".join(f"{c:g}" for c in sorted({s["num_cpus"] for s in todo}))
                log(f"Ray: {info['address']}, {info['num_cpus']} CPUs; CPUs per trial: {per}")
                distributed.run_trials(
                    todo,
                    None,
                    int(sweep["failures"]["max_retries"]),
                    on_result,
                    on_failure,
                    trial_fn=run_trial,
                )
    finally:
        table.close()
    wall = time.perf_counter() - t0
    log(f"sweep {sweep['name']}: {ok} ran ok, {len(failed)} failed, in {wall:.1f} s; table {out / RESULTS}")
    return {
        "out": str(out),
        "trials": len(specs),
        "ran": ok + len(failed),
        "ok": ok,
        "failed": failed,
        "skipped_done": len(specs) - len(todo),
        "wall_s": wall,
        "table": str(out / RESULTS),
    }
