"""The comparison of tuning runs: ``comparison.md``, ``reward_vs_episodes.png`` and ``front.png``.

For each method directory (``OUT/<method>/``): the budget, the best reward the method reports (best.json), the
final mean reward (last 10 % of its episodes), the best parameters and their vibration and responsiveness
ratios against Table 1. Because each method scores its best set on its own draws, every best set is also
re-scored on the same few common contexts (the most frequent training contexts), together with Table 1 (reward
-2 with unit weights) and cN (Table 1's parameters with the simple jerk limit J = [-J, J]); the winner is decided there.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np

from agents.common import read_history
from agents.pareto import pareto_indices

KEYS = ("scenario", "dead_time", "bandwidth_hz", "stiffness_class", "pole_stiffness", "payload")


def _score(contexts, params, variant, cfg) -> dict[str, float]:
    from admitgym.envs.scoring import ReferenceCache, RewardWeights, reward_terms, rollout_metrics

    env_cfg = cfg["env"]
    from admitgym.envs.context import load_env_config

    ov_all = env_cfg["episode_overrides"]
    if ov_all is None:
        ov_all = load_env_config(env_cfg["config"]).get("episode_overrides") or {}
    weights = RewardWeights(**(env_cfg["weights"] or {}))
    cache = _score.cache  # type: ignore[attr-defined]
    out = []
    for ctx in contexts:
        ov = dict(ov_all.get(ctx.scenario, {}) or {})
        ref = cache.setdefault(id(cfg), ReferenceCache()).get(ctx, ov)
        out.append(reward_terms(rollout_metrics(ctx, params, variant, ov), ref, weights))
    return {k: float(np.mean([t[k] for t in out])) for k in ("reward", "vibration_ratio", "responsiveness_ratio")}


_score.cache = {}  # type: ignore[attr-defined]


def compare(out: Path, methods: list[str], n_contexts: int = 6) -> dict[str, Any]:
    """Write the comparison of ``OUT/<method>/`` runs into ``out``; return the figures."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from admitgym.control.params import LimiterParams
    from admitgym.envs.context import Context

    out = Path(out)
    runs = {}
    for m in methods:
        d = out / m
        runs[m] = {
            "history": read_history(d / "history.csv"),
            "best": json.loads((d / "best.json").read_text()),
            "run": json.loads((d / "run.json").read_text()),
        }
    cfg = runs[methods[0]]["run"]["config"]
    counts = Counter(tuple(r[k] for k in KEYS) for m in methods for r in runs[m]["history"])
    contexts = [Context(**dict(zip(KEYS, key))) for key, _ in counts.most_common(n_contexts)]
    paper = LimiterParams.paper()
    cn = _score(contexts, paper, "cN", cfg)
    table1 = _score(contexts, paper, "cP", cfg)

    rows = []
    for m in methods:
        h, b, r = runs[m]["history"], runs[m]["best"], runs[m]["run"]
        rewards = np.array([x["reward"] for x in h])
        tail = rewards[-max(1, len(rewards) // 10) :]
        common = _score(contexts, LimiterParams.from_mapping(b["params"]), "cP", cfg)
        rows.append(
            {
                "method": m,
                "episodes": len(h),
                "best_reward": float(b["reward"]),
                "final_mean": float(tail.mean()),
                "params": {k: float(b["params"][k]) for k in ("J", "Js", "Jy", "H")},
                "vibration_ratio": float(b.get("vibration_ratio", np.nan)),
                "responsiveness_ratio": float(b.get("responsiveness_ratio", np.nan)),
                "common": common,
                "wall_s": float(r.get("wall_s") or np.nan),
            }
        )
    winner = max(rows, key=lambda x: x["common"]["reward"])

    lines = [
        "# Tuning comparison",
        "",
        f"Same environment, reward and budget for every method; contexts from `{cfg['env']['context_set']}`, "
        f"seed {runs[methods[0]]['run']['seed']}. Table 1 scores {table1['reward']:.3f} on the common contexts "
        f"(-2 with unit weights, less its own contact-loss and violation penalties), "
        f"cN (Table 1 parameters, simple jerk limit J = [-J, J]) {cn['reward']:.3f} "
        f"(vibration x{cn['vibration_ratio']:.2f}, responsiveness x{cn['responsiveness_ratio']:.2f}).",
        "",
        "| method | episodes | best reward | final mean (last 10 %) | J | Js | Jy | H | vib. ratio | resp. ratio "
        f"| reward on {len(contexts)} common contexts (vib., resp.) | wall s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for x in rows:
        p, c = x["params"], x["common"]
        lines.append(
            f"| {x['method']} | {x['episodes']} | {x['best_reward']:.3f} | {x['final_mean']:.3f} | {p['J']:.0f} "
            f"| {p['Js']:.0f} | {p['Jy']:.0f} | {p['H']:.0f} | {x['vibration_ratio']:.2f} "
            f"| {x['responsiveness_ratio']:.2f} | {c['reward']:.3f} ({c['vibration_ratio']:.2f}, "
            f"{c['responsiveness_ratio']:.2f}) | {x['wall_s']:.1f} |"
        )
    lines += [
        f"| Table 1 | - | {table1['reward']:.3f} | - | {paper.J:.0f} | {paper.Js:.0f} | {paper.Jy:.0f} | {paper.H:.0f} "
        f"| 1.00 | 1.00 | {table1['reward']:.3f} "
        "(1.00, 1.00) | - |",
        "",
        f"**Winner: {winner['method']}** (highest reward of its best parameter set on the common contexts, "
        f"{winner['common']['reward']:.3f} against Table 1's {table1['reward']:.3f}).",
        "",
    ]
    if winner["common"]["reward"] < table1["reward"]:
        lines += ["No method beats Table 1 on the common contexts at this budget; a larger budget is needed.", ""]
    lines += [
        "`best reward` is what each method reports for its own best set (random search: best candidate, "
        "optimistic with one episode per candidate; CMA-ES: final mean re-evaluated; RL: deterministic action on "
        "the most common context). Plots: `reward_vs_episodes.png`, `front.png`.",
        "",
    ]
    (out / "comparison.md").write_text("\n".join(lines))

    fig, ax = plt.subplots(figsize=(8, 5))
    for i, m in enumerate(methods):
        r = np.array([x["reward"] for x in runs[m]["history"]])
        ep = np.arange(1, len(r) + 1)
        w = max(1, min(50, len(r) // 10))
        ma = np.convolve(r, np.ones(w) / w, mode="valid")
        color = f"C{i}"
        ax.plot(ep, np.maximum.accumulate(r), color=color, label=f"{m}: running best")
        ax.plot(ep[w - 1 :], ma, color=color, ls="--", alpha=0.8, label=f"{m}: moving average ({w})")
    ax.axhline(table1["reward"], color="k", lw=0.8, label="Table 1")
    ax.set_xlabel("simulated episodes")
    ax.set_ylabel("reward")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "reward_vs_episodes.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 6))
    allpts = []
    for i, m in enumerate(methods):
        pts = np.array([[x["vibration_ratio"], x["responsiveness_ratio"]] for x in runs[m]["history"]])
        allpts.append(pts)
        ax.scatter(pts[:, 0], pts[:, 1], s=6, alpha=0.4, color=f"C{i}", label=m)
    pts = np.vstack(allpts)
    front = pts[pareto_indices(pts)]
    ax.plot(front[:, 0], front[:, 1], "k-", lw=1.2, label="Pareto front")
    ax.scatter([1.0], [1.0], marker="*", s=250, color="gold", edgecolor="k", zorder=5, label="Table 1")
    ax.scatter([cn["vibration_ratio"]], [cn["responsiveness_ratio"]], marker="X", s=150, color="red", zorder=5,
               label=f"cN (mean of {len(contexts)} contexts)")  # fmt: skip
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("vibration / Table 1")
    ax.set_ylabel("responsiveness error / Table 1")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(out / "front.png", dpi=120)
    plt.close(fig)
    return {"rows": rows, "winner": winner["method"], "table1": table1, "cN": cn, "contexts": len(contexts)}
