"""The tuning map: a Markdown report with PNG plots from a sweep directory (``admitgym report --sweep DIR``).

Two kinds of data go in:

* every simulated tuning episode of every trial (``trials/*/run/history.csv``): a parameter set (J, Js, Jy, H)
  on one context, with its vibration and responsiveness error relative to Table 1 on the same context, and
  its contact losses. Random-search episodes sample the parameter box uniformly (in the action's log scale),
  so they are the unbiased map; the rules are computed from them when there are enough;
* each trial's best parameters evaluated on the held-out contexts (``results.csv``).

The report holds: the vibration-responsiveness front per context (dead time x stiffness class) with Table 1
and cN marked, vibration, responsiveness error and contact-loss rate against each of J, Js, Jy, H, the dead
time and the contact stiffness, the held-out front with the profiles on it and their parameters, and tuning
rules computed from the data, each with its statistic, or a plain statement that the data do not support it.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from agents.sweep import load_results

PARAMS = ("J", "Js", "Jy", "H")
TABLE1 = {"J": 300.0, "Js": 500.0, "Jy": 30.0, "H": 3000.0, "A": 5.0, "P": 0.015}
# The paper, section 3.2: "higher A, J, Jy and Js and a smaller H result in higher responsiveness and larger
# vibration". Sign of the expected rank correlation with (vibration, responsiveness error).
PAPER_SIGNS = {"J": (1, -1), "Js": (1, -1), "Jy": (1, -1), "H": (-1, 1)}
MIN_EPISODES = 30  # random-search episodes needed to compute rules from them alone
ALPHA = 0.01


# -- data ---------------------------------------------------------------------------------------------
def load_episodes(sweep_dir: Path, rows: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Every tuning episode of the ok trials as columns (numbers as float arrays, text as object arrays)."""
    cols: dict[str, list[Any]] = {}
    for r in rows:
        if r.get("status") != "ok" or not r.get("run_dir"):
            continue
        path = Path(sweep_dir) / str(r["run_dir"]) / "history.csv"
        if not path.exists():
            continue
        with path.open(newline="") as fh:
            for h in csv.DictReader(fh):
                h = {**h, "trial_id": r["trial_id"], "method": r["method"]}
                for k, v in h.items():
                    cols.setdefault(k, []).append(v)
    out: dict[str, np.ndarray] = {}
    for k, v in cols.items():
        try:
            out[k] = np.asarray(v, dtype=float)
        except ValueError:
            out[k] = np.asarray(v, dtype=object)
    if out:
        out["J_over_A"] = out["J"] / TABLE1["A"]
        out["loss"] = (out["contact_losses"] > 0).astype(float)
    return out


def pareto(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Indices of the points not dominated in (x, y), both minimised, sorted by x (:mod:`agents.pareto`)."""
    from agents.pareto import pareto_indices

    return pareto_indices(np.column_stack([x, y]))


def _select(ep: Mapping[str, np.ndarray], mask: np.ndarray) -> dict[str, np.ndarray]:
    return {k: v[mask] for k, v in ep.items()}


# -- rules --------------------------------------------------------------------------------------------
def stump(x: np.ndarray, loss: np.ndarray) -> dict[str, Any]:
    """The threshold on ``x`` that best separates contact-loss episodes (a decision stump, most significant split).

    Returns the threshold, the loss rates below and above it, the counts, Fisher's exact p-value, the
    ``direction`` ("below" or "above": where losses are more frequent) and whether the data support the split
    (p < ALPHA and one side's rate at least twice the other's); ``why`` says why not when they don't.
    """
    from scipy.stats import fisher_exact

    n, n_loss = len(x), int(loss.sum())
    res: dict[str, Any] = {"episodes": n, "losses": n_loss, "supported": False}
    if n_loss < 5 or n - n_loss < 5:
        res["why"] = (
            f"only {n_loss} of {n} episodes lost contact" if n_loss < 5 else "almost every episode lost contact"
        )
        return res
    order = np.argsort(x)
    xs, ls = x[order], loss[order]
    cum = np.cumsum(ls)
    best = None
    min_side = max(10, n // 10)  # at least a tenth of the episodes on each side: no edge effects
    cands = sorted({int(q) for q in np.linspace(min_side, n - min_side, 101)})
    for i in cands:
        while 0 < i < n and xs[i] == xs[i - 1]:  # split between distinct values only
            i += 1
        if i < min_side or i > n - min_side:
            continue
        k = int(cum[i - 1])
        p = float(fisher_exact([[k, i - k], [n_loss - k, (n - i) - (n_loss - k)]])[1])
        if best is None or p < best[0]:
            best = (p, i, k / i, (n_loss - k) / (n - i))
    if best is None:
        res["why"] = "the parameter does not vary enough"
        return res
    p, i, below, above = best
    t = float(math.sqrt(xs[i - 1] * xs[i]))
    res.update(threshold=t, rate_below=float(below), rate_above=float(above), n_below=i, n_above=n - i, p=p)
    res["direction"] = "below" if below > above else "above"
    hi, lo = max(below, above), min(below, above)
    res["supported"] = bool(p < ALPHA and hi >= 2 * lo)
    if not res["supported"]:
        if p >= ALPHA:
            res["why"] = f"the best split ({t:.3g}) is not significant (Fisher p = {p:.2g})"
        else:
            res["why"] = f"the best split ({t:.3g}) gives loss rates of {below:.0%} and {above:.0%}, less than 2x apart"
    return res


def ja_threshold(ja: np.ndarray, loss: np.ndarray) -> dict[str, Any]:
    """:func:`stump` on J/A: the paper's "when J/A is small, low-frequency, high-amplitude oscillations"."""
    return stump(ja, loss)


def trends(ep: Mapping[str, np.ndarray]) -> list[dict[str, Any]]:
    """Spearman rank correlations of J, Js, Jy, H with vibration and responsiveness error, against the paper."""
    from scipy.stats import spearmanr

    out = []
    ok = ep["loss"] == 0
    for k in PARAMS:
        for j, (fig, label) in enumerate((("vibration_ratio", "vibration"), ("responsiveness_ratio", "resp. error"))):
            x, y = ep[k][ok], ep[fig][ok]
            if len(x) < 10 or np.ptp(x) == 0:
                out.append({"param": k, "figure": label, "rho": float("nan"), "p": float("nan"), "verdict": "too few"})
                continue
            rho, p = spearmanr(x, y)
            rho, p = float(rho), float(p)
            want = PAPER_SIGNS[k][j]
            if p < ALPHA and abs(rho) >= 0.1:
                verdict = "agrees with the paper" if np.sign(rho) == want else "contradicts the paper"
            else:
                verdict = "no clear effect"
            out.append({"param": k, "figure": label, "rho": rho, "p": p, "verdict": verdict, "n": len(x)})
    return out


def context_effects(ep: Mapping[str, np.ndarray]) -> list[dict[str, Any]]:
    """How the contact-loss rate and the best attainable vibration change with dead time and stiffness."""
    from scipy.stats import spearmanr

    out = []
    for key, label in (("dead_time", "dead time"), ("pole_stiffness", "contact stiffness")):
        x = ep[key]
        if np.ptp(x) == 0:
            out.append({"key": label, "verdict": "not varied in this sweep"})
            continue
        rho, p = spearmanr(x, ep["loss"])
        levels = np.unique(x)
        rates = {float(v): float(ep["loss"][x == v].mean()) for v in levels}
        best = {}
        for v in levels:
            m = (x == v) & (ep["loss"] == 0) & (ep["responsiveness_ratio"] <= 1.1)
            best[float(v)] = float(ep["vibration_ratio"][m].min()) if m.any() else float("nan")
        rho, p = float(rho), float(p)
        verdict = (
            ("more contact losses at higher " if rho > 0 else "fewer contact losses at higher ") + label
            if p < ALPHA and abs(rho) >= 0.1
            else f"no clear effect of the {label} on contact loss"
        )
        out.append({"key": label, "rho": rho, "p": p, "loss_rate": rates, "best_vibration": best, "verdict": verdict})
    return out


def region_rule(best: list[dict[str, Any]]) -> str:
    """Where the quietest parameter sets of the contexts (responsiveness within 1.1x, no loss) lie."""
    if len(best) < 3:
        return "- Where the quietest sets lie: too few contexts with a set within 1.1x Table 1's responsiveness."
    ja = np.array([b["J"] for b in best]) / TABLE1["A"]
    jyj = np.array([b["Jy"] / b["J"] for b in best])
    jsj = np.array([b["Js"] / b["J"] for b in best])
    h = np.array([b["H"] for b in best])
    vib = np.array([b["vibration_ratio"] for b in best])

    def rng(x: np.ndarray) -> str:
        return f"{_num(float(np.min(x)))}-{_num(float(np.max(x)))} (median {_num(float(np.median(x)))})"

    return (
        f"- **Where the quiet sets lie**: in each of the {len(best)} contexts, the quietest set within 1.1x Table 1's "
        f"responsiveness error and without contact loss ({_num(float(np.median(vib)))}x Table 1's vibration, "
        f"median) has J/A {rng(ja)}, Js/J {rng(jsj)}, Jy/J {rng(jyj)} and H {rng(h)} 1/s; Table 1 has J/A 60, "
        f"Js/J 1.67, Jy/J 0.1, H 3000. Start there: J just above eq. (32)'s minimum, a much lower Jy and a "
        f"steeper H than Table 1's."
        if np.median(ja) < 120 and np.median(jyj) < 0.1 and np.median(h) > 3000
        else f"- **Where the quiet sets lie**: in each of the {len(best)} contexts, the quietest set within 1.1x "
        f"Table 1's responsiveness error and without contact loss has J/A {rng(ja)}, Js/J {rng(jsj)}, Jy/J "
        f"{rng(jyj)} and H {rng(h)} 1/s (Table 1: J/A 60, Js/J 1.67, Jy/J 0.1, H 3000)."
    )


# -- cN and Table 1 on a representative context of each group ------------------------------------------
def cn_markers(groups: list[tuple[str, float, str]], ep, overrides: Mapping[str, Any]) -> dict[tuple, tuple]:
    """(responsiveness ratio, vibration ratio, contact losses) of cN / Table 1 per (scenario, dead time, class)."""
    from admitgym.control.params import LimiterParams
    from admitgym.envs.context import Context
    from admitgym.envs.scoring import rollout_metrics

    paper = LimiterParams.paper()
    out = {}
    for scen, dt, cls in groups:
        m = (ep["scenario"] == scen) & (ep["dead_time"] == dt) & (ep["stiffness_class"] == cls)
        ctx = Context(
            scenario=scen,
            dead_time=float(dt),
            bandwidth_hz=float(np.median(ep["bandwidth_hz"][m])),
            stiffness_class=cls,
            pole_stiffness=float(np.median(ep["pole_stiffness"][m])),
            payload=float(np.median(ep["payload"][m])),
        )
        ov = dict(overrides.get(scen, {}) or {})
        ref = rollout_metrics(ctx, paper, "cP", ov)
        cn = rollout_metrics(ctx, paper, "cN", ov)
        out[(scen, dt, cls)] = (
            cn["responsiveness"] / ref["responsiveness"] if ref["responsiveness"] > 0 else float("nan"),
            cn["vibration"] / ref["vibration"] if ref["vibration"] > 0 else float("nan"),
            int(cn["contact_losses"]),
        )
    return out


# -- plots --------------------------------------------------------------------------------------------
def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_fronts(ep, scen: str, cn: Mapping[tuple, tuple], path: Path) -> list[dict[str, Any]]:
    """One panel per (stiffness class, dead time): the episodes, the no-loss front, Table 1 and cN."""
    plt = _plt()
    m0 = ep["scenario"] == scen
    classes = [c for c in ("soft", "medium", "stiff") if (ep["stiffness_class"][m0] == c).any()]
    dts = sorted(set(ep["dead_time"][m0].tolist()))
    fig, axes = plt.subplots(
        len(classes),
        len(dts),
        figsize=(3.1 * len(dts) + 0.6, 2.8 * len(classes) + 1.0),
        squeeze=False,
        sharex=True,
        sharey=True,
    )
    best_rows = []
    for i, cls in enumerate(classes):
        for j, dt in enumerate(dts):
            ax = axes[i][j]
            m = m0 & (ep["stiffness_class"] == cls) & (ep["dead_time"] == dt)
            x, y, loss = ep["responsiveness_ratio"][m], ep["vibration_ratio"][m], ep["loss"][m] > 0
            ax.scatter(x[~loss], y[~loss], s=9, c="tab:blue", alpha=0.45, lw=0, label="episode")
            ax.scatter(x[loss], y[loss], s=14, c="tab:red", marker="x", lw=0.8, label="contact lost")
            if (~loss).any():
                idx = np.flatnonzero(~loss)
                f = idx[pareto(x[idx], y[idx])]
                ax.plot(x[f], y[f], "-", c="k", lw=1.2, label="front (no loss)")
                ok = idx[x[idx] <= 1.1]
                if ok.size:
                    b = ok[np.argmin(y[ok])]
                    sel = {k: ep[k][m][b] for k in ("J", "Js", "Jy", "H", "vibration_ratio", "responsiveness_ratio")}
                    best_rows.append({"scenario": scen, "dead_time": dt, "stiffness_class": cls, **sel})
            ax.plot([1], [1], "*", ms=12, c="gold", mec="k", label="Table 1")
            if (scen, dt, cls) in cn:
                cx, cy, closs = cn[(scen, dt, cls)]
                ax.plot([cx], [cy], "s", ms=7, c="tab:purple", mec="k", label="cN" + (" (lost)" if closs else ""))
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.grid(True, which="both", alpha=0.2)
            ax.set_title(f"{cls}, dead time {dt * 1e3:.1f} ms", fontsize=9)
            _ticks(ax)
            if i == len(classes) - 1:
                ax.set_xlabel("responsiveness error / Table 1")
            if j == 0:
                ax.set_ylabel("vibration / Table 1")
            ax.tick_params(labelsize=7)
    h, lab = axes[0][0].get_legend_handles_labels()
    seen = dict(zip(lab, h))
    for row in axes:
        for ax in row:
            for hh, ll in zip(*ax.get_legend_handles_labels()):
                seen.setdefault(ll, hh)
    fig.suptitle(f"{scen}: vibration-responsiveness front per context (lower left is better)", y=0.995, fontsize=10)
    fig.legend(
        list(seen.values()), list(seen), loc="upper center", bbox_to_anchor=(0.5, 0.965), ncol=len(seen), fontsize=8,
        frameon=False,
    )  # fmt: skip
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return best_rows


def _ticks(ax, x: bool = True, y: bool = True) -> None:
    """Plain numbers on log axes (1, 2, 5 x 10^k), no minor-tick labels."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    fmt = FuncFormatter(lambda v, _: f"{v:g}")
    for on, axis in ((x, ax.xaxis), (y, ax.yaxis)):
        if on and axis.get_scale() == "log":
            lo, hi = sorted(axis.get_view_interval())
            narrow = lo > 0 and hi / lo < 4  # less than about half a decade: label 1..9 x 10^k
            wide = lo > 0 and hi / lo > 300  # more than about 2.5 decades: label the decades only
            subs = tuple(float(k) for k in range(1, 10)) if narrow else (1.0,) if wide else (1.0, 2.0, 5.0)
            axis.set_major_locator(LogLocator(base=10, subs=subs))
            axis.set_major_formatter(fmt)
            axis.set_minor_formatter(NullFormatter())


def _binned(ax, x: np.ndarray, y: np.ndarray, log: bool, color: str, stat=np.median) -> None:
    if len(x) < 8 or np.ptp(x) == 0:
        return
    lo, hi = (np.log10(x.min()), np.log10(x.max())) if log else (x.min(), x.max())
    levels = np.unique(x)
    if len(levels) <= 8:
        centers = levels
        vals = [stat(y[x == v]) for v in levels]
    else:
        edges = np.linspace(lo, hi, 9)
        xb = np.log10(x) if log else x
        k = np.clip(np.digitize(xb, edges) - 1, 0, 7)
        centers, vals = [], []
        for b in range(8):
            if (k == b).sum() >= 3:
                c = (edges[b] + edges[b + 1]) / 2
                centers.append(10**c if log else c)
                vals.append(stat(y[k == b]))
    ax.plot(centers, vals, "-o", c=color, ms=3, lw=1.5)


def plot_dependence(ep, path: Path) -> None:
    """Vibration, responsiveness error and contact-loss rate against J, Js, Jy, H, dead time and stiffness."""
    plt = _plt()
    keys = [("J", "J (rad/s³)", True), ("Js", "Js (rad/s³)", True), ("Jy", "Jy (rad/s³)", True)]
    keys += [
        ("H", "H (1/s)", True),
        ("dead_time", "dead time (ms)", False),
        ("pole_stiffness", "stiffness (kN/m)", True),
    ]
    scale = {"dead_time": 1e3, "pole_stiffness": 1e-3}
    fig, axes = plt.subplots(3, len(keys), figsize=(3.0 * len(keys), 8.2), squeeze=False)
    loss = ep["loss"] > 0
    for j, (k, label, log) in enumerate(keys):
        x = ep[k] * scale.get(k, 1.0)
        for i, (fig_key, ylab) in enumerate(
            (("vibration_ratio", "vibration / Table 1"), ("responsiveness_ratio", "resp. error / Table 1"))
        ):
            ax = axes[i][j]
            y = ep[fig_key]
            ax.scatter(x[~loss], y[~loss], s=6, alpha=0.35, c="tab:blue", lw=0)
            ax.scatter(x[loss], y[loss], s=10, marker="x", c="tab:red", lw=0.7)
            _binned(ax, x[~loss], y[~loss], log, "k")
            ax.set_yscale("log")
            ax.axhline(1.0, c="gray", lw=0.8, ls=":")
            if j == 0:
                ax.set_ylabel(ylab)
        ax = axes[2][j]
        _binned(ax, x, ep["loss"], log, "tab:red", stat=np.mean)
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(label)
        if j == 0:
            ax.set_ylabel("contact-loss rate")
        for i in range(3):
            a = axes[i][j]
            if log:
                a.set_xscale("log")
            if k in TABLE1:
                a.axvline(TABLE1[k], c="gold", lw=1.5, ls="--")
            a.grid(True, which="both", alpha=0.2)
            a.tick_params(labelsize=7)
            _ticks(a)
    fig.suptitle(
        "Each episode: blue = contact kept, red x = contact lost; black = binned median; gold dashed = Table 1",
        fontsize=10,
    )
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_heldout(rows: list[dict[str, Any]], path: Path) -> list[dict[str, Any]]:
    """The trials' best profiles on the held-out contexts, the front among those without contact loss."""
    plt = _plt()
    rows = [r for r in rows if r.get("heldout_ratio_vibration") is not None]
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    colors = {"random": "tab:blue", "cmaes": "tab:green", "ppo": "tab:orange", "sac": "tab:brown"}
    for meth in sorted({r["method"] for r in rows}):
        rr = [r for r in rows if r["method"] == meth]
        x = np.array([r["heldout_ratio_responsiveness"] for r in rr])
        y = np.array([r["heldout_ratio_vibration"] for r in rr])
        lost = np.array([(r.get("heldout_contact_losses") or 0) > 0 for r in rr])
        c = colors.get(meth, "k")
        ax.scatter(x[~lost], y[~lost], c=c, s=28, label=meth, edgecolors="k", lw=0.4)
        if lost.any():
            ax.scatter(x[lost], y[lost], facecolors="none", edgecolors=c, s=28, label=f"{meth} (contact lost)")
    front: list[dict[str, Any]] = []
    ok = [r for r in rows if (r.get("heldout_contact_losses") or 0) == 0]
    if ok:
        x = np.array([r["heldout_ratio_responsiveness"] for r in ok])
        y = np.array([r["heldout_ratio_vibration"] for r in ok])
        f = pareto(x, y)
        ax.plot(x[f], y[f], "-", c="k", lw=1.2, label="front (no loss)")
        front = [ok[i] for i in f]
    ax.plot([1], [1], "*", ms=15, c="gold", mec="k", label="Table 1")
    cn = [(r["heldout_cn_x"], r["heldout_cn_y"]) for r in rows if r.get("heldout_cn_x") is not None]
    if cn:
        ax.plot([np.mean([c[0] for c in cn])], [np.mean([c[1] for c in cn])], "s", ms=9, c="tab:purple", mec="k",
                label="cN")  # fmt: skip
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.25)
    _ticks(ax)
    ax.set_xlabel("held-out responsiveness error / Table 1")
    ax.set_ylabel("held-out vibration / Table 1")
    ax.set_title("Each trial's best profile on the held-out contexts", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return front


# -- the report ---------------------------------------------------------------------------------------
def _fmt(v: Any, nd: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "-"
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    return str(v)


def _heldout_means(rows: list[dict[str, Any]], scenarios: list[str]) -> None:
    for r in rows:
        xs = [r.get(f"{s}_cN_ratio_responsiveness") for s in scenarios]
        ys = [r.get(f"{s}_cN_ratio_vibration") for s in scenarios]
        if all(v is not None for v in xs + ys) and xs:
            r["heldout_cn_x"], r["heldout_cn_y"] = float(np.mean(xs)), float(np.mean(ys))


def write_report(
    sweep_dir: str | Path, out: str | Path | None = None, cn: bool = True, log: Callable[[str], None] = print
) -> Path:
    """Write ``report.md`` and its PNGs into ``out`` (default SWEEP/report); return the Markdown's path."""
    from admitgym.errors import AdmitgymError

    sweep_dir = Path(sweep_dir)
    if not (sweep_dir / "results.csv").exists():
        raise AdmitgymError(f"--sweep {sweep_dir}: no results.csv; is it a directory of `admitgym sweep`?")
    meta = json.loads((sweep_dir / "sweep.json").read_text()) if (sweep_dir / "sweep.json").exists() else {}
    all_rows = load_results(sweep_dir)
    rows = [r for r in all_rows if r.get("status") == "ok"]
    if not rows:
        raise AdmitgymError(f"{sweep_dir}: no finished trials to report on")
    out = Path(out) if out else sweep_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    ep = load_episodes(sweep_dir, rows)
    if not ep:
        raise AdmitgymError(f"{sweep_dir}: the trials have no history.csv")
    scen_eval = meta.get("config", {}).get("evaluation", {}).get("scenarios") or sorted(
        {k[: -len("_ratio_vibration")] for k in rows[0] if k.endswith("_ratio_vibration") and "_cN_" not in k}
    )
    _heldout_means(rows, scen_eval)
    overrides = {}
    cfg = meta.get("config", {}).get("train", {})
    if isinstance(cfg, dict):
        overrides = (cfg.get("env") or {}).get("episode_overrides") or {}
    if not overrides:  # the environment config's defaults
        from admitgym.envs.context import load_env_config

        overrides = load_env_config().get("episode_overrides") or {}

    rs = ep["method"] == "random"
    basis = _select(ep, rs) if rs.sum() >= MIN_EPISODES else ep
    basis_name = "random-search episodes" if rs.sum() >= MIN_EPISODES else "all tuning episodes"
    n_ep = len(ep["reward"])

    md: list[str] = []
    name = meta.get("config", {}).get("name") or sweep_dir.name
    methods = sorted({r["method"] for r in rows})
    failed = [r for r in all_rows if r.get("status") != "ok"]
    md += [f"# Tuning map: sweep `{name}`", ""]
    md += [
        f"{len(rows)} finished trials ({', '.join(methods)}), {len(failed)} failed; {n_ep} simulated tuning episodes "
        f"({int(rs.sum())} of them random search); held-out evaluation on {', '.join(scen_eval)}. "
        f"Vibration is the 15 Hz high-pass torque std during contact, responsiveness error the RMS velocity error "
        f"against the ideal admittance in free motion; both are divided by Table 1's value on the same context "
        f"(so Table 1 sits at 1, 1; lower is better). A contact loss is a bounce off the pole after first contact, "
        f"the low-frequency, high-amplitude oscillation of the paper's section 3.2.",
        "",
    ]

    # rules first: that is what a reader wants
    md += ["## Tuning rules the data support", "", f"Computed from {len(basis['reward'])} {basis_name}.", ""]
    th = ja_threshold(basis["J_over_A"], basis["loss"])
    if th["supported"] and th["direction"] == "below":
        md.append(
            f"- **Keep J/A above {th['threshold']:.0f} (J above {th['threshold'] * TABLE1['A']:.0f} rad/s³ with "
            f"A = 5 rad/s²).** Below it {th['rate_below']:.0%} of the episodes lost contact ({th['n_below']} "
            f"episodes), above it {th['rate_above']:.0%} ({th['n_above']}); Fisher's exact p = {th['p']:.1g}. "
            f'This is the paper\'s "when J/A is small, low-frequency and high-amplitude oscillations took place".'
        )
    elif th["supported"]:
        md.append(
            f"- J/A and contact loss: **the data do not support the paper's low-J/A threshold**; contact is lost "
            f"more often *above* J/A = {th['threshold']:.0f} ({th['rate_above']:.0%} of {th['n_above']} episodes) "
            f"than below ({th['rate_below']:.0%} of {th['n_below']}; Fisher p = {th['p']:.1g}): a high J lets the "
            f"arm bounce off the pole as cN does. Within the box (J/A >= {1 / (TABLE1['P'] + 0.002):.0f}, eq. (32)), a "
            f"small J/A shows no "
            f"low-frequency bounce."
        )
    else:
        md.append(
            f"- J/A and contact loss: **the data do not support a threshold** ({th.get('why', '')}). "
            f"The paper's low-J/A oscillation is not seen as contact loss in this sweep."
        )
    others = {
        "H": (basis["H"], "H", "1/s"),
        "Js_over_J": (basis["Js"] / basis["J"], "Js/J", ""),
        "Jy_over_J": (basis["Jy"] / basis["J"], "Jy/J", ""),
    }
    for x, label, unit in others.values():
        st = stump(x, basis["loss"])
        if not st["supported"]:
            md.append(f"- {label} and contact loss: no supported threshold ({st.get('why', '')}).")
            continue
        keep = "above" if st["direction"] == "below" else "below"
        md.append(
            f"- **Keep {label} {keep} {_num(st['threshold'])}{(' ' + unit) if unit else ''}**: contact was lost in "
            f"{st['rate_below']:.0%} of the {st['n_below']} episodes below it and {st['rate_above']:.0%} of the "
            f"{st['n_above']} above (Fisher p = {st['p']:.1g})."
        )
    tr = trends(basis)
    for k in PARAMS:
        v, r = [t for t in tr if t["param"] == k]
        exp = "raises" if PAPER_SIGNS[k][0] > 0 else "lowers"
        md.append(
            f"- Higher {k}: vibration rho = {_fmt(v['rho'], 2)} ({v['verdict']}), responsiveness error "
            f"rho = {_fmt(r['rho'], 2)} ({r['verdict']}); the paper says higher {k} {exp} vibration and "
            f"{'responsiveness' if PAPER_SIGNS[k][0] > 0 else 'lowers responsiveness'}."
            if k != "H"
            else f"- Higher H: vibration rho = {_fmt(v['rho'], 2)} ({v['verdict']}), responsiveness error "
            f"rho = {_fmt(r['rho'], 2)} ({r['verdict']}); the paper says a smaller H gives higher responsiveness "
            f"and larger vibration."
        )
    for c in context_effects(basis):
        if "rho" not in c:
            md.append(f"- {c['key'].capitalize()}: {c['verdict']}.")
            continue
        rates = ", ".join(f"{_lvl(c['key'], v)}: {p:.0%}" for v, p in c["loss_rate"].items())
        bests = ", ".join(f"{_lvl(c['key'], v)}: {_fmt(b, 2)}" for v, b in c["best_vibration"].items())
        md.append(
            f"- {c['key'].capitalize()}: {c['verdict']} (Spearman rho = {c['rho']:.2f}, p = {c['p']:.1g}; "
            f"contact-loss rate {rates}). Lowest vibration / Table 1 with responsiveness error <= 1.1x and no "
            f"loss: {bests}."
        )
    rules_end = len(md)  # the region rule is inserted here once the fronts are known
    md += [
        "",
        "rho: Spearman rank correlation over the episodes that kept contact; an effect counts when |rho| >= 0.1 "
        f"and p < {ALPHA}. J, Js and Jy are drawn jointly (Js and Jy as multiples of J), so their correlations "
        "are not independent.",
        "",
    ]

    # fronts per context
    md += ["## The vibration-responsiveness front per context", ""]
    best_rows: list[dict[str, Any]] = []
    for scen in sorted(set(ep["scenario"].tolist())):
        m = ep["scenario"] == scen
        groups = sorted({(scen, float(d), str(c)) for d, c in zip(ep["dead_time"][m], ep["stiffness_class"][m])})
        markers = {}
        if cn:
            log(f"report: cN and Table 1 on {len(groups)} representative {scen} contexts")
            markers = cn_markers(groups, ep, overrides)
        png = f"front_{scen}.png"
        best_rows += plot_fronts(ep, scen, markers, out / png)
        md += [f"![front {scen}]({png})", ""]
    md[rules_end:rules_end] = [region_rule(best_rows)]
    if best_rows:
        md += [
            "The lowest-vibration episode per context with responsiveness error at most 1.1x Table 1 and no contact "
            "loss (one episode each: a starting point, not a verdict):",
            "",
            "| context | J | Js | Jy | H | J/A | vibration | resp. error |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for b in best_rows:
            md.append(
                f"| {b['scenario']}, {b['stiffness_class']}, {b['dead_time'] * 1e3:.1f} ms | {b['J']:.0f} | "
                f"{b['Js']:.0f} | {b['Jy']:.1f} | {b['H']:.0f} | {b['J'] / TABLE1['A']:.0f} | "
                f"{b['vibration_ratio']:.2f} | {b['responsiveness_ratio']:.2f} |"
            )
        md.append("")
    md += ["## How vibration, responsiveness and contact loss depend on each parameter", ""]
    plot_dependence(basis, out / "dependence.png")
    md += ["![dependence](dependence.png)", "", f"From {len(basis['reward'])} {basis_name}.", ""]

    # held-out
    md += ["## Tuned profiles on the held-out contexts", ""]
    front = plot_heldout(rows, out / "heldout.png")
    md += ["![held-out](heldout.png)", ""]
    cnx = [r["heldout_cn_x"] for r in rows if r.get("heldout_cn_x") is not None]
    if cnx:
        cny = [r["heldout_cn_y"] for r in rows if r.get("heldout_cn_y") is not None]
        md.append(
            f"cN on the same held-out contexts: vibration {np.mean(cny):.2f}x, responsiveness error "
            f"{np.mean(cnx):.2f}x Table 1."
        )
        md.append("")
    md += [
        "Profiles on the held-out front (no contact loss), with Table 1 for reference:",
        "",
        "| trial | method | J | Js | Jy | H | J/A | vibration | resp. error | losses | profile |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
        f"| Table 1 | paper | 300 | 500 | 30 | 3000 | 60 | 1 | 1 | "
        f"{_fmt(rows[0].get(f'{scen_eval[0]}_paper_contact_losses') if scen_eval else None)} | "
        "configs/profiles/paper-table1.yaml |",
    ]
    for r in front:
        md.append(
            f"| {r['trial_id']} | {r['method']} | {r['J']:.0f} | {r['Js']:.0f} | {r['Jy']:.1f} | {r['H']:.0f} | "
            f"{r['J_over_A']:.0f} | {r['heldout_ratio_vibration']:.2f} | {r['heldout_ratio_responsiveness']:.2f} | "
            f"{r.get('heldout_contact_losses') or 0} | {r['profile']} |"
        )
    dom = [
        r for r in front if r["heldout_ratio_vibration"] < 1 and r["heldout_ratio_responsiveness"] <= 1.0
    ]  # dominate Table 1
    md.append("")
    if dom:
        b = min(dom, key=lambda r: r["heldout_ratio_vibration"])
        md.append(
            f"{len(dom)} profile(s) dominate Table 1 on the held-out contexts (less vibration, no worse "
            f"responsiveness, no contact loss); the quietest is `{b['profile']}` ({b['method']}): "
            f"{b['heldout_ratio_vibration']:.2f}x vibration, {b['heldout_ratio_responsiveness']:.2f}x "
            "responsiveness error."
        )
    else:
        md.append("No trial's profile dominates Table 1 on the held-out contexts in this sweep.")
    md.append("")
    by_method = {}
    for r in rows:
        by_method.setdefault(r["method"], []).append(r)
    md += ["| method | trials | median held-out vibration | median resp. error | trials with contact loss |"]
    md += ["|---|---|---|---|---|"]
    for meth, rr in sorted(by_method.items()):
        hv = [r["heldout_ratio_vibration"] for r in rr if r.get("heldout_ratio_vibration") is not None]
        hr = [r["heldout_ratio_responsiveness"] for r in rr if r.get("heldout_ratio_responsiveness") is not None]
        nl = sum((r.get("heldout_contact_losses") or 0) > 0 for r in rr)
        md.append(f"| {meth} | {len(rr)} | {_fmt(float(np.median(hv)) if hv else None, 3)} | "
                  f"{_fmt(float(np.median(hr)) if hr else None, 3)} | {nl} |")  # fmt: skip
    if failed:
        md += ["", "Failed trials: " + ", ".join(f"`{r['trial_id']}` ({r.get('error')})" for r in failed) + "."]
    md.append("")
    path = out / "report.md"
    tmp = path.with_name("report.md.tmp")
    tmp.write_text("\n".join(md))
    tmp.replace(path)
    log(f"wrote {path} with {len(list(out.glob('*.png')))} plots")
    return path


def _num(v: float) -> str:
    return f"{v:.0f}" if abs(v) >= 100 else f"{v:.3g}"


def _lvl(key: str, v: float) -> str:
    return f"{v * 1e3:.1f} ms" if key == "dead time" else f"{v / 1e3:.0f} kN/m"
