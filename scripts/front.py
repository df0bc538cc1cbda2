"""The vibration-responsiveness front of the (J, Js, Jy, H) box for contact plus hand guidance.

Every candidate (uniform in the action box, plus a local cloud around Table 1) runs on the same training
contexts of both scenarios; the plot shows contact vibration against hand-guiding responsiveness error, both
relative to Table 1 on the same contexts, with the no-loss Pareto front, Table 1, cN and any profiles given.

    python scripts/front.py --candidates 160 --local 120 --seed 1 --out docs/img/front.png \
        --profile configs/profiles/ur3e-tuned.yaml
"""

from __future__ import annotations

import argparse
import json
from multiprocessing import Pool
from pathlib import Path

import numpy as np

from admitgym.control import LimiterParams
from admitgym.envs.action import ActionMap
from admitgym.envs.context import Context
from admitgym.envs.scoring import rollout_metrics

P0 = LimiterParams.paper()
CONTEXTS = [
    Context("contact", 0.006, 25.0, "medium", 1e5, 0.0),
    Context("contact", 0.005, 25.0, "stiff", 2e5, 0.0),
    Context("contact", 0.007, 20.0, "soft", 5e4, 0.5),
    Context("hand", 0.006, 25.0, "medium", 1e5, 0.0),
    Context("hand", 0.005, 30.0, "medium", 1e5, 0.5),
    Context("hand", 0.007, 20.0, "medium", 1e5, 0.0),
]
OVERRIDES = {"contact": {"duration": 3.0}, "hand": {"duration": 4.0}}


def score(job: tuple[dict, str]) -> list[dict]:
    params, variant = job
    p = LimiterParams.from_mapping(params)
    return [rollout_metrics(c, p, variant, OVERRIDES[c.scenario]) for c in CONTEXTS]


def ratios(m: list[dict], ref: list[dict]) -> dict[str, float]:
    c = [i for i, x in enumerate(CONTEXTS) if x.scenario == "contact"]
    h = [i for i, x in enumerate(CONTEXTS) if x.scenario == "hand"]
    return {
        "contact_vibration": float(np.mean([m[i]["vibration"] / ref[i]["vibration"] for i in c])),
        "hand_vibration": float(np.mean([m[i]["vibration"] / ref[i]["vibration"] for i in h])),
        "hand_responsiveness": float(np.mean([m[i]["responsiveness"] / ref[i]["responsiveness"] for i in h])),
        "contact_losses": int(sum(m[i]["contact_losses"] for i in c)),
        "violations": int(sum(m[i]["violations"] for i in range(len(m)))),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--candidates", type=int, default=160, help="uniform candidates in the box (default 160)")
    ap.add_argument("--local", type=int, default=120, help="candidates around Table 1, std 0.2 (default 120)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--profile", action="append", default=[], help="profiles to mark (repeatable)")
    ap.add_argument("--out", default="runs/front.png", help="PNG path; a JSON with the data goes beside it")
    args = ap.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from tqdm import tqdm

    from admitgym import profile as prof
    from admitgym._version import code_version

    am = ActionMap()
    rng = np.random.default_rng(args.seed)
    a0 = am.to_action(P0)
    actions = [rng.uniform(-1, 1, 4) for _ in range(args.candidates)]
    actions += [np.clip(a0 + rng.normal(0, 0.2, 4), -1, 1) for _ in range(args.local)]
    jobs = [(P0.to_dict(), "cP"), (P0.to_dict(), "cN")]
    jobs += [(am.to_params(a, P0).to_dict(), "cP") for a in actions]
    named = [(Path(p).stem, prof.load(p).params.joint(0)) for p in args.profile]
    jobs += [(p.to_dict(), "cP") for _, p in named]
    with Pool(2) as pool:
        results = list(tqdm(pool.imap(score, jobs), total=len(jobs), desc="front", unit="set"))
    ref = results[0]
    rows = [{**ratios(m, ref), **{k: job[0][k] for k in ("J", "Js", "Jy", "H")}} for job, m in zip(jobs, results)]
    table1, cn, cands, marked = rows[0], rows[1], rows[2 : 2 + len(actions)], rows[2 + len(actions) :]
    ok = [r for r in cands if r["contact_losses"] == 0 and r["violations"] == 0]
    front = []
    for r in sorted(ok, key=lambda r: (r["hand_responsiveness"], r["contact_vibration"])):
        if not front or r["contact_vibration"] < front[-1]["contact_vibration"]:
            front.append(r)

    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    bad = [r for r in cands if r not in ok]
    ax.scatter([r["hand_responsiveness"] for r in ok], [r["contact_vibration"] for r in ok], s=12, c="tab:blue",
               alpha=0.5, label="candidates, no contact loss")  # fmt: skip
    ax.scatter([r["hand_responsiveness"] for r in bad], [r["contact_vibration"] for r in bad], s=12, marker="x",
               c="tab:gray", alpha=0.5, label="candidates that lose contact or hit a torque cap")  # fmt: skip
    ax.step([r["hand_responsiveness"] for r in front], [r["contact_vibration"] for r in front], where="post",
            c="tab:blue", lw=1.5, label="front (no loss)")  # fmt: skip
    ax.scatter([1.0], [1.0], marker="*", s=300, c="gold", edgecolor="k", zorder=5, label="Table 1 (paper)")
    ax.scatter([cn["hand_responsiveness"]], [cn["contact_vibration"]], marker="s", s=80, c="tab:red",
               edgecolor="k", zorder=5, label=f"cN ({cn['contact_losses']} contact losses)")  # fmt: skip
    for (name, _), r in zip(named, marked):
        ax.scatter([r["hand_responsiveness"]], [r["contact_vibration"]], marker="D", s=80, c="tab:green",
                   edgecolor="k", zorder=6, label=f"{name} ({r['contact_losses']} losses)")  # fmt: skip
    ax.axvline(1.1, c="k", ls=":", lw=0.8)
    ax.axhline(0.7, c="k", ls=":", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("hand-guiding responsiveness error / Table 1")
    ax.set_ylabel("contact vibration (15 Hz high-pass motor torque) / Table 1")
    ax.set_title(f"The (J, Js, Jy, H) box on {len(CONTEXTS)} training contexts (3 contact, 3 hand)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    doc = {"settings": vars(args), "code_version": code_version(), "contexts": [c.to_dict() for c in CONTEXTS],
           "table1": table1, "cN": cn, "front": front, "marked": dict(zip([n for n, _ in named], marked)),
           "candidates": cands}  # fmt: skip
    out.with_suffix(".json").write_text(json.dumps(doc, indent=1))
    print(f"wrote {out} and {out.with_suffix('.json')}")
    within = [r for r in front if r["hand_responsiveness"] <= 1.1]
    if within:
        q = min(within, key=lambda r: r["contact_vibration"])
        print(
            "quietest no-loss set within 1.1x Table 1's responsiveness: "
            f"contact vibration x{q['contact_vibration']:.2f}, responsiveness x{q['hand_responsiveness']:.2f} "
            f"(J={q['J']:.0f} Js={q['Js']:.0f} Jy={q['Jy']:.1f} H={q['H']:.0f})"
        )


if __name__ == "__main__":
    main()
