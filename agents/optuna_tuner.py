"""A constrained multi-objective tuner on Optuna: the Pareto front of vibration against responsiveness.

Objectives (both minimised, ratios to Table 1 by the project's one aggregation rule: the geometric mean over
the study's contexts of the per-episode ratios, :mod:`agents.evaluation`): ``vibration`` (15 Hz high-pass std
of the true motor torque) and ``response`` (contact: force settling time; hand: lag error of the low-passed
velocity against eq. (5)). Constraints (feasible when <= 0): contact losses minus Table 1's on the same
episodes, torque-cap violation ticks minus Table 1's, and eq. (32)'s margin A/J - T - P (always < 0 by
construction, checked anyway). Sampler: NSGA-II (``optuna.sampler: nsga2``, population
``optuna.population``) or multi-objective TPE (``tpe``), seeded.

Common random numbers: every trial runs on the same ``optuna.contexts`` training contexts (drawn once with the
seed, half per scenario, each on one of the environment's drawn twins), so trials compare parameter sets,
not lucky contexts. Trial 0 is Table 1 itself (its episodes are the references, counted in the budget); the
budget is ``episodes`` simulated episodes, ``episodes // contexts`` trials.

Search space (:func:`params_from_unit`), four numbers in [0, 1], wider than the environment's box and valid by
construction (:class:`admitgym.control.params.LimiterParams` checks it):

- J, log-uniform on [100, 6000] rad/s^3; P = max(P_Table1, 1.001 (A/J - T)) so eq. (32)'s P >= A/J - T holds
  below Table 1's J floor of A / (P + T) = 294;
- Jy / J, log-uniform on [0.005, 0.98];
- h = HT / (1 + HT), uniform on [h(1.02 / P), 0.99]: the discrete slope, which saturates at 1/T, so equal steps
  in h are equal steps of the limiter's behaviour (H >= 1/P, eq. (32));
- the knee Js / H (rad/s^2, the acceleration where the bound Js - H a crosses 0), log-uniform on
  [1.02 J / H, max(2 A, 10.2 J / H)], so Js > J.

Storage: an SQLite file ``OUT/study.db`` by default (``optuna.storage`` or ``--storage`` for a shared RDB such
as ``postgresql://...``): an interrupted study resumes where it stopped, several machines can work on one
study, and ``optuna-dashboard sqlite:///OUT/study.db`` browses it. Output: ``front.csv`` and ``front.png``
(the feasible Pareto front from ``study.best_trials``, with 95 % bootstrap intervals over the study's
contexts), ``best.json`` (the front point with the highest mean reward, the selection rule every tuner uses),
``history.csv``.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from admitgym.control.params import LimiterParams
from admitgym.errors import ConfigError

J_RANGE = (100.0, 6000.0)
JY_RANGE = (0.005, 0.98)
H_TOP = 0.99
UNIT_KEYS = ("J_unit", "Jy_unit", "h_unit", "knee_unit")
FRONT_COLUMNS = (
    "point", "trial", "J", "Js", "Jy", "H", "P", "reward", "vibration", "vibration_ci_low", "vibration_ci_high",
    "response", "response_ci_low", "response_ci_high", "contact_vibration", "contact_settling", "contact_impact",
    "hand_vibration", "hand_lag", "extra_contact_losses", "extra_violations",
)  # fmt: skip


def _log_map(u: float, lo: float, hi: float) -> float:
    return lo * (hi / lo) ** float(np.clip(u, 0.0, 1.0))


def _log_unmap(v: float, lo: float, hi: float) -> float:
    return math.log(v / lo) / math.log(hi / lo)


def _bounds(J: float, base: LimiterParams) -> tuple[float, float, float]:
    A, P0, T = float(base.A), float(base.P), float(base.T)
    P = max(P0, 1.001 * (A / J - T))
    h_lo = (1.02 / P) * T / (1.0 + (1.02 / P) * T)
    return P, h_lo, A


def params_from_unit(u: Mapping[str, float], base: LimiterParams | None = None) -> LimiterParams:
    """The parameter set of a point of the unit search space (see module); always valid."""
    base = base or LimiterParams.paper()
    J = _log_map(u["J_unit"], *J_RANGE)
    P, h_lo, A = _bounds(J, base)
    T = float(base.T)
    Jy = J * _log_map(u["Jy_unit"], *JY_RANGE)
    h = h_lo + float(np.clip(u["h_unit"], 0.0, 1.0)) * (H_TOP - h_lo)
    H = h / (T * (1.0 - h))
    k_lo = 1.02 * J / H
    knee = _log_map(u["knee_unit"], k_lo, max(2.0 * A, 10.0 * k_lo))
    return base.replace(J=J, Jy=Jy, H=H, Js=knee * H, P=P)


def unit_from_params(p: LimiterParams) -> dict[str, float]:
    """The inverse of :func:`params_from_unit` (for one-joint sets with the base's A, T)."""
    J, Jy, H, Js = float(p.J), float(p.Jy), float(p.H), float(p.Js)
    _, h_lo, A = _bounds(J, p)
    T = float(p.T)
    h = H * T / (1.0 + H * T)
    k_lo = 1.02 * J / H
    return {
        "J_unit": _log_unmap(J, *J_RANGE),
        "Jy_unit": _log_unmap(Jy / J, *JY_RANGE),
        "h_unit": (h - h_lo) / (H_TOP - h_lo),
        "knee_unit": _log_unmap(Js / H, k_lo, max(2.0 * A, 10.0 * k_lo)),
    }


# -- episodes -------------------------------------------------------------------------------------------
def _episode(job: tuple) -> dict[str, Any]:
    from admitgym.envs.scoring import rollout_metrics

    ctx, ov, params = job
    return rollout_metrics(ctx, params, "cP", ov)


def study_contexts(cfg: Mapping[str, Any], n: int, seed: int) -> list:
    """``n`` training contexts drawn once (seeded), split evenly over the config's scenarios, each on a drawn twin."""
    from dataclasses import replace

    from agents.common import context_sampler, make_env

    cs = context_sampler(cfg)
    env = make_env(cfg)
    rng = np.random.default_rng([int(seed), 31337])
    out = []
    for i in range(n):
        s = cs.scenarios[i % len(cs.scenarios)]
        c = replace(replace(cs, scenarios=(s,)).sample(rng, env.n_twins))
        out.append(c)
    env.close()
    return out


def _score(metrics: list[dict[str, Any]], refs: list[dict[str, Any]], ctxs: list) -> dict[str, Any]:
    """The objectives, constraints and per-scenario ratios of a trial's episodes against Table 1's."""
    from admitgym.envs.scoring import RewardWeights, log_ratio, reward_terms

    terms = [reward_terms(m, r, RewardWeights()) for m, r in zip(metrics, refs)]
    lv = np.array([t["log_vibration_ratio"] for t in terms])
    lr = np.array([t["log_responsiveness_ratio"] for t in terms])
    out: dict[str, Any] = {
        "log_vibration": lv.tolist(),
        "log_response": lr.tolist(),
        "vibration": float(np.exp(lv.mean())),
        "response": float(np.exp(lr.mean())),
        "reward": float(np.mean([t["reward"] for t in terms])),
        "extra_contact_losses": int(sum(m["contact_losses"] - r["contact_losses"] for m, r in zip(metrics, refs))),
        "extra_violations": int(sum(m["violations"] - r["violations"] for m, r in zip(metrics, refs))),
    }
    for s, cols in (("contact", ("vibration", "settling", "impact")), ("hand", ("vibration", "lag"))):
        idx = [i for i, c in enumerate(ctxs) if c.scenario == s]
        keys = {"vibration": ("vibration", 1e-3), "settling": ("settling_s", 0.02), "impact": ("impact_ratio", 1e-3),
                "lag": ("lag_error", 1e-4)}  # fmt: skip
        for col in cols:
            k, floor = keys[col]
            vals = [log_ratio(metrics[i][k], refs[i][k], floor) for i in idx]
            out[f"{s}_{col}"] = float(np.exp(np.mean(vals))) if vals else float("nan")
    return out


# -- the study ------------------------------------------------------------------------------------------
def _sampler(oc: Mapping[str, Any], seed: int):
    import optuna

    if oc["sampler"] == "nsga2":
        return optuna.samplers.NSGAIISampler(population_size=int(oc["population"]), seed=seed)
    return optuna.samplers.TPESampler(seed=seed, multivariate=True)


def run(
    cfg: dict[str, Any], out: Path, episodes: int, seed: int, progress: bool = True, storage: str | None = None
) -> dict[str, Any]:
    import optuna

    from agents.common import HistoryWriter, config_hash, history_row, make_env, write_json
    from agents.common import _code_version as code_version_str
    from agents.evaluation import default_workers

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    oc = cfg["optuna"]
    n_ctx = int(oc["contexts"])
    n_trials = episodes // n_ctx
    if n_trials < 2:
        raise ConfigError(f"optuna: episodes = {episodes} gives fewer than 2 trials of {n_ctx} contexts each")
    out = Path(out)
    storage = storage or oc.get("storage") or f"sqlite:///{(out / 'study.db').resolve()}"
    name = oc.get("study_name") or f"admitgym-{config_hash(cfg)[:12]}"
    study = optuna.create_study(
        study_name=name, storage=storage, directions=["minimize", "minimize"], sampler=_sampler(oc, seed),
        load_if_exists=True,
    )  # fmt: skip
    study.set_user_attr("objectives", ["vibration_ratio", "response_ratio"])
    study.set_user_attr("code_version", code_version_str())
    study.set_user_attr("config_hash", config_hash(cfg))
    ctxs = study_contexts(cfg, n_ctx, seed)
    env = make_env(cfg)
    ovs = [env.overrides_for(c) for c in ctxs]
    env.close()
    base = LimiterParams.paper()
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    history = HistoryWriter(out / "history.csv", append=bool(done))
    workers = default_workers()
    import multiprocessing as mp

    pool = mp.get_context("spawn").Pool(workers) if workers > 1 else None
    pmap = pool.imap if pool is not None else map
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_trials, initial=len(done), unit="trial", dynamic_ncols=True)
    try:
        # the references: Table 1 on the study's contexts (trial 0 of a new study, counted in the budget)
        refs = list(pmap(_episode, [(c, o, base) for c, o in zip(ctxs, ovs)]))
        if not done:
            study.enqueue_trial(unit_from_params(base), user_attrs={"table1": True})
        episode = len(done) * n_ctx
        batch = max(1, int(oc["batch"]))
        while len(done) < n_trials:
            trials = [study.ask() for _ in range(min(batch, n_trials - len(done)))]
            plist = []
            for tr in trials:
                u = {k: tr.suggest_float(k, 0.0, 1.0) for k in UNIT_KEYS}
                plist.append(params_from_unit(u, base))
            jobs = [(c, o, p) for p in plist for c, o in zip(ctxs, ovs)]
            ms = list(pmap(_episode, jobs))
            for j, (tr, p) in enumerate(zip(trials, plist)):
                m = ms[j * n_ctx : (j + 1) * n_ctx]
                sc = _score(m, refs, ctxs)
                margin = float(p.A) / float(p.J) - float(p.T) - float(p.P)
                cons = [float(sc["extra_contact_losses"]), float(sc["extra_violations"]), margin]
                for key, c in zip(("extra_contact_losses", "extra_violations", "eq32_margin"), cons):
                    tr.set_constraint(key, c)  # read by the sampler and by study.best_trials (feasible: <= 0)
                tr.set_user_attr("constraints", cons)
                tr.set_user_attr("params", {k: float(v) for k, v in p.to_dict().items() if not isinstance(v, list)})
                for k, v in sc.items():
                    tr.set_user_attr(k, v)
                study.tell(tr, [sc["vibration"], sc["response"]])
                for c, mm, rr in zip(ctxs, m, refs):
                    episode += 1
                    history.write(_history(episode, c, p, mm, rr, history_row))
                done.append(tr)
                if bar is not None:
                    bar.update(1)
    finally:
        history.close()
        if bar is not None:
            bar.close()
        if pool is not None:
            pool.close()
            pool.join()
    front = write_front(study, out, seed)
    if not front:
        raise ConfigError("optuna: no feasible trial (every set lost contact or hit a torque cap more than Table 1)")
    best = max(front, key=lambda r: r["reward"])
    doc = {
        "params": {k: best[k] for k in ("J", "Js", "Jy", "H", "P")} | _rest(base),
        "reward": best["reward"],
        "method": "optuna",
        "vibration_ratio": best["vibration"],
        "responsiveness_ratio": best["response"],
        "front_point": best["point"],
        "trial": best["trial"],
        "n_trials": len(study.trials),
        "n_episodes": episode,
        "study": {"storage": storage if storage.startswith("sqlite") else "(RDB)", "name": name},
        "selection": "the front point with the highest mean reward on the study's common contexts",
    }
    write_json(out / "best.json", doc)
    return doc


def _rest(base: LimiterParams) -> dict[str, float]:
    return {k: float(getattr(base, k)) for k in ("M", "B", "K", "V", "A", "T")}


def _history(episode, ctx, params, m, ref, history_row) -> dict[str, Any]:
    from admitgym.envs.scoring import RewardWeights, reward_terms

    terms = reward_terms(m, ref, RewardWeights())
    info = {**terms, "metrics": m, "context": ctx.to_dict(), "params": params.to_dict()}
    return history_row(episode, info)


def front_rows(study, seed: int = 0) -> list[dict[str, Any]]:
    """The feasible Pareto front of a study (``study.best_trials``), sorted by vibration, with intervals."""
    from agents.evaluation import bootstrap_mean_ci

    rows = []
    for tr in sorted(study.best_trials, key=lambda t: t.values[0]):
        a = tr.user_attrs
        r = {"trial": tr.number, **{k: a["params"][k] for k in ("J", "Js", "Jy", "H", "P")}, "reward": a["reward"]}
        for k in ("vibration", "response"):
            lo, hi = bootstrap_mean_ci(np.asarray(a[f"log_{k}"]), seed)
            r[k], r[f"{k}_ci_low"], r[f"{k}_ci_high"] = a[k], float(np.exp(lo)), float(np.exp(hi))
        for k in ("contact_vibration", "contact_settling", "contact_impact", "hand_vibration", "hand_lag",
                  "extra_contact_losses", "extra_violations"):  # fmt: skip
            r[k] = a.get(k, float("nan"))
        rows.append(r)
    for i, r in enumerate(rows):
        r["point"] = i
    return rows


def write_front(study, out: Path, seed: int = 0) -> list[dict[str, Any]]:
    """front.csv and front.png of a study; returns the rows."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = front_rows(study, seed)
    with (Path(out) / "front.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FRONT_COLUMNS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in FRONT_COLUMNS})
    done = [t for t in study.trials if t.values is not None]
    feas = [t for t in done if all(c <= 0 for c in t.user_attrs.get("constraints", [1]))]
    infeas = [t for t in done if t not in feas]
    fig, ax = plt.subplots(figsize=(7, 6))
    if infeas:
        ax.scatter([t.values[0] for t in infeas], [t.values[1] for t in infeas], s=8, c="0.8", label="infeasible")
    ax.scatter([t.values[0] for t in feas], [t.values[1] for t in feas], s=8, c="C0", alpha=0.5, label="feasible")
    if rows:
        x = np.array([r["vibration"] for r in rows])
        y = np.array([r["response"] for r in rows])
        xe = [x - [r["vibration_ci_low"] for r in rows], [r["vibration_ci_high"] for r in rows] - x]
        ye = [y - [r["response_ci_low"] for r in rows], [r["response_ci_high"] for r in rows] - y]
        ax.errorbar(x, y, xerr=xe, yerr=ye, fmt="o-", c="k", ms=4, lw=1, elinewidth=0.6,
                    label="Pareto front (95 % CI over the study's contexts)")  # fmt: skip
        for r in rows:
            ax.annotate(str(r["point"]), (r["vibration"], r["response"]), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")  # fmt: skip
    ax.scatter([1.0], [1.0], marker="*", s=250, c="gold", edgecolor="k", zorder=5, label="Table 1")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("vibration / Table 1")
    ax.set_ylabel("response (settling time; hand lag error) / Table 1")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    ax.set_title(f"{len(done)} trials, study {study.study_name}", fontsize=9)
    fig.tight_layout()
    fig.savefig(Path(out) / "front.png", dpi=120)
    plt.close(fig)
    return rows


def read_front(run_dir: Path) -> list[dict[str, Any]]:
    path = Path(run_dir) / "front.csv"
    if not path.exists():
        raise ConfigError(f"{path}: missing; --front-point and --target need a run of `admitgym tune --method optuna`")
    with path.open(newline="") as fh:
        return [
            {k: (int(v) if k in ("point", "trial") else float(v)) for k, v in r.items()} for r in csv.DictReader(fh)
        ]


def parse_target(expr: str) -> list[tuple[str, str, float]]:
    """``"hand_lag<=1.1,contact_vibration<=0.9"`` -> [(column, op, value), ...]; bad input names itself."""
    out = []
    for part in [p.strip() for p in expr.split(",") if p.strip()]:
        for op in ("<=", ">="):
            if op in part:
                col, _, val = part.partition(op)
                col = col.strip()
                if col not in FRONT_COLUMNS:
                    raise ConfigError(f"--target {part!r}: unknown column {col!r} (known: {list(FRONT_COLUMNS)})")
                try:
                    out.append((col, op, float(val)))
                except ValueError:
                    raise ConfigError(f"--target {part!r}: {val.strip()!r} is not a number") from None
                break
        else:
            raise ConfigError(f"--target {part!r}: expected COLUMN<=VALUE or COLUMN>=VALUE")
    if not out:
        raise ConfigError(f"--target {expr!r}: empty")
    return out


def pick_front_point(run_dir: Path, point: int | None = None, target: str | None = None) -> dict[str, Any]:
    """A front point by index, or the least-vibration point meeting ``target``; with its ``params``."""
    rows = read_front(run_dir)
    if not rows:
        raise ConfigError(f"{run_dir}/front.csv: the front is empty")
    if point is not None and target:
        raise ConfigError("--front-point and --target: give one of them")
    if point is not None:
        if not 0 <= point < len(rows):
            raise ConfigError(f"--front-point {point}: the front has points 0..{len(rows) - 1}")
        r = rows[point]
    else:
        conds = parse_target(target or "")
        ok = [r for r in rows if all((r[c] <= v) if op == "<=" else (r[c] >= v) for c, op, v in conds)]
        if not ok:
            raise ConfigError(f"--target {target!r}: no front point meets it ({len(rows)} points in front.csv)")
        r = min(ok, key=lambda x: x["vibration"])
    base = LimiterParams.paper()
    params = {**_rest(base), **{k: r[k] for k in ("J", "Js", "Jy", "H", "P")}}
    return {"point": int(r["point"]), "trial": int(r["trial"]), "params": params, "row": r}
