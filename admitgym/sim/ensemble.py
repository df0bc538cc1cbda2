"""The paper's claims over the twin's unknowns: N plausible twins drawn from ``configs/twin/ensemble.yaml``,
each claim evaluated on each twin, and the fraction of twins in which it holds with a 95 % interval.

Each twin is one draw of the unknowns (:mod:`admitgym.sim.unknowns`) plus one noise seed (the current noise
of every rollout of that twin). Draws and seeds come from ``numpy.random.default_rng(seed)``: first the
unit-cube points (Latin hypercube by default, see the config's ``sampling``), then N noise seeds.

Per twin, with its dead time D (``servo.dead_time``), the runs (:data:`RUNS`) are:

- ``contact``: Experiment II at D, cN and cP; ``hand``: Experiment I at D, cN and cP;
  ``circle``: Experiment III at D, cN and cP;
- ``contact_plus``: Experiment II at D + 6 ms, cN; ``contact_zero``: Experiment II at dead time 0, cN and cP.

The claims (:data:`CLAIMS`), each a function of those runs' statistics (:func:`evaluate_claims`):

- ``bounce``: (a) cN bounces where cP holds: in ``contact``, cN's contact losses > 0 and cP's == 0.
- ``lower_table2`` / ``lower_table3`` / ``lower_table4``: (b) per table: cP's statistic is strictly lower than
  cN's on every signal of the table: Table 2 = ``hand`` q, v, a, j, f_c; Table 3 = ``contact`` q, v, a, j,
  f_c; Table 4 = ``circle`` 15 Hz high-pass f_c of each of the six joints. ``lower_all``: all three at once.
- ``dead_time_growth``: (c) cN's vibration grows with dead time: V(0) < V(D) < V(D + 6 ms), where V is
  the contact vibration of :func:`~admitgym.sim.metrics.evaluate_rollout` (std of the 15 Hz high-pass f_c of
  joint 0 from first contact to 4 s) of cN in ``contact_zero``, ``contact`` and ``contact_plus``.
- ``no_bounce_without_dead_time``: (d) in ``contact_zero``, cN and cP both have 0 contact losses.

A statistic that is NaN (an empty window) makes the comparison false. A twin whose integration blew up in
any run (MuJoCo's bad-acceleration warning, :func:`unstable`) is recorded with ``"unstable": true`` and left
out of every fraction: its statistics describe MuJoCo's reset, not the arm. The interval of a fraction k/N is
Clopper-Pearson's exact 95 % interval (:func:`binomial_interval`, ``scipy.stats.binomtest``).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from admitgym.sim.metrics import SIGNALS
from admitgym.sim.unknowns import Unknowns

#: Added to the twin's dead time for claim (c), s (12 physics steps of 0.5 ms).
DEAD_TIME_INCREMENT = 0.006

#: run name -> (scenario, controllers, dead-time rule: "twin", "plus" or "zero").
RUNS: dict[str, tuple[str, tuple[str, ...], str]] = {
    "contact": ("contact", ("cN", "cP"), "twin"),
    "hand": ("hand", ("cN", "cP"), "twin"),
    "circle": ("circle", ("cN", "cP"), "twin"),
    "contact_plus": ("contact", ("cN",), "plus"),
    "contact_zero": ("contact", ("cN", "cP"), "zero"),
}

#: claim -> (the paper's statement, the runs it needs).
CLAIMS: dict[str, tuple[str, tuple[str, ...]]] = {
    "bounce": ("(a) cN bounces where cP holds (contact)", ("contact",)),
    "lower_table2": ("(b) cP lower than cN on every Table 2 signal (hand)", ("hand",)),
    "lower_table3": ("(b) cP lower than cN on every Table 3 signal (contact)", ("contact",)),
    "lower_table4": ("(b) cP lower than cN on every Table 4 joint (circle)", ("circle",)),
    "lower_all": ("(b) cP lower on every Table 2, 3 and 4 signal", ("hand", "contact", "circle")),
    "dead_time_growth": ("(c) cN vibration V(0) < V(D) < V(D + 6 ms)", ("contact_zero", "contact", "contact_plus")),
    "no_bounce_without_dead_time": ("(d) no bounce at dead time 0 (cN and cP)", ("contact_zero",)),
}


def binomial_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Clopper-Pearson's exact interval of a proportion k/n (``binomtest(k, n).proportion_ci(method="exact")``);
    (0, 1) when n = 0."""
    if n == 0:
        return 0.0, 1.0
    from scipy.stats import binomtest

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="exact")
    return float(ci.low), float(ci.high)


def _lower(cp: Sequence[float], cn: Sequence[float]) -> bool:
    return bool(all(a < b for a, b in zip(cp, cn)))  # NaN compares false


def evaluate_claims(stats: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> dict[str, bool | None]:
    """{claim: holds} from one twin's ``{run: {controller: stats}}`` (stats as :func:`run_twin` records them:
    :func:`~admitgym.sim.metrics.table_stats` plus ``vibration``). A claim whose runs are missing is None."""

    def has(runs: Sequence[str]) -> bool:
        return all(r in stats for r in runs)

    out: dict[str, bool | None] = {c: None for c in CLAIMS}
    if has(("contact",)):
        c = stats["contact"]
        out["bounce"] = c["cN"]["contact_losses"] > 0 and c["cP"]["contact_losses"] == 0
        out["lower_table3"] = _lower([c["cP"][s] for s in SIGNALS], [c["cN"][s] for s in SIGNALS])
    if has(("hand",)):
        h = stats["hand"]
        out["lower_table2"] = _lower([h["cP"][s] for s in SIGNALS], [h["cN"][s] for s in SIGNALS])
    if has(("circle",)):
        out["lower_table4"] = _lower(stats["circle"]["cP"]["f_c_hp"], stats["circle"]["cN"]["f_c_hp"])
    if has(("hand", "contact", "circle")):
        out["lower_all"] = bool(out["lower_table2"] and out["lower_table3"] and out["lower_table4"])
    if has(("contact_zero", "contact", "contact_plus")):
        v0, vd, vp = (stats[r]["cN"]["vibration"] for r in ("contact_zero", "contact", "contact_plus"))
        out["dead_time_growth"] = bool(v0 < vd < vp)
    if has(("contact_zero",)):
        z = stats["contact_zero"]
        out["no_bounce_without_dead_time"] = z["cN"]["contact_losses"] == 0 and z["cP"]["contact_losses"] == 0
    return out


def twin_scenarios(
    unknowns: Unknowns, values: Mapping[str, float], fixed: Sequence[str] | Mapping[str, Any], runs: Sequence[str]
) -> dict[str, Any]:
    """{run: Scenario} of one twin: the shipped scenario, the ``fixed`` overrides (``--set``, a calibration),
    the twin's values, and the run's dead-time rule."""
    from admitgym.sim.scenario import load_scenario

    out = {}
    for run in runs:
        name, _, rule = RUNS[run]
        sc = load_scenario(name, fixed)
        sc = sc.with_overrides(unknowns.overrides(values, sc))
        if rule != "twin":
            step = sc.get("physics.timestep")
            dt = 0.0 if rule == "zero" else sc.get("servo.dead_time") + DEAD_TIME_INCREMENT
            sc = sc.with_overrides({"servo.dead_time": round(round(dt / step) * step, 12)})
        out[run] = sc
    return out


def unstable(twin: Any) -> bool:
    """The twin's integration diverged since its last reset (MuJoCo's bad-QACC warning; MuJoCo then resets)."""
    import mujoco

    return int(twin.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number) > 0


def run_twin(job: Mapping[str, Any]) -> dict[str, Any]:
    """One twin: every run its claims need, ``{"stats": {run: {controller: stats}}, "claims": {...}}``.

    ``job``: ``unknowns``, ``values`` ({label: value}), ``fixed`` (overrides), ``seed`` (noise), ``runs``.
    """
    from admitgym.sim.metrics import evaluate_rollout, table_stats
    from admitgym.sim.rollout import run_scenario
    from admitgym.sim.twin import Twin

    scenarios = twin_scenarios(job["unknowns"], job["values"], job["fixed"], job["runs"])
    stats: dict[str, dict[str, Any]] = {}
    diverged = []
    for run, sc in scenarios.items():
        stats[run] = {}
        twin = Twin(sc, seed=job["seed"])
        for ctrl in RUNS[run][1]:
            r = run_scenario(sc, None, ctrl, seed=job["seed"], twin=twin)
            if unstable(twin):
                diverged.append(f"{run}.{ctrl}")
            stats[run][ctrl] = {**table_stats(r), "vibration": evaluate_rollout(r)["vibration"]}
    dead_times = {run: sc.get("servo.dead_time") for run, sc in scenarios.items()}
    return {"stats": stats, "claims": evaluate_claims(stats), "dead_times": dead_times, "diverged": diverged}


def pool_map(fn: Callable[[Any], Any], items: Sequence[Any], workers: int, desc: str, progress: bool = True) -> list:
    """``[fn(x) for x in items]`` over a process pool of ``workers`` (in process for 1), in order, with a tqdm
    progress bar on stderr."""
    from tqdm import tqdm

    bar = tqdm(total=len(items), desc=desc, unit="twin", file=sys.stderr, disable=not progress, dynamic_ncols=True)
    out: list[Any] = [None] * len(items)
    try:
        if workers <= 1 or len(items) <= 1:
            for i, x in enumerate(items):
                out[i] = fn(x)
                bar.update(1)
            return out
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as ex:
            futures = {ex.submit(fn, x): i for i, x in enumerate(items)}
            for fut in as_completed(futures):
                out[futures[fut]] = fut.result()
                bar.update(1)
        return out
    finally:
        bar.close()


def run_ensemble(
    unknowns: Unknowns,
    n: int,
    seed: int = 0,
    fixed: Mapping[str, Any] | None = None,
    workers: int = 1,
    claims: Sequence[str] | None = None,
    progress: bool = True,
) -> dict[str, Any]:
    """N twins, their claims and the fraction of each claim (see the module docstring).

    ``fixed``: dotted overrides applied to every twin; an unknown whose key is fixed is not drawn.
    Returns ``{"n", "seed", "unknowns", "fixed", "claims": {claim: {...}}, "twins": [...]}``.
    """
    from admitgym.sim.scenario import make_scenario

    fixed = dict(fixed or {})
    space = unknowns.without(list(fixed))
    claims = list(CLAIMS) if claims is None else list(claims)
    runs = sorted({r for c in claims for r in CLAIMS[c][1]}, key=list(RUNS).index)
    rng = np.random.default_rng(seed)
    ref = make_scenario().with_overrides({k: v for k, v in fixed.items() if k.startswith("physics.")})
    u, values = space.draw(n, rng, ref)
    noise_seeds = [int(s) for s in rng.integers(0, 2**31 - 1, size=n)]
    jobs = [{"unknowns": space, "values": v, "fixed": fixed, "seed": s, "runs": runs}
            for v, s in zip(values, noise_seeds)]  # fmt: skip
    results = pool_map(run_twin, jobs, workers, "twins", progress)
    twins = []
    for i, (v, s, res) in enumerate(zip(values, noise_seeds, results)):
        twins.append({"index": i, "noise_seed": s, "unit": [float(x) for x in u[i]], "parameters": v,
                      "unstable": bool(res["diverged"]), "diverged_runs": res["diverged"],
                      "dead_times": res["dead_times"], "outcomes": {c: res["claims"][c] for c in claims},
                      "stats": res["stats"]})  # fmt: skip
    summary = {}
    stable = [t for t in twins if not t["unstable"]]
    m = len(stable)
    for c in claims:
        k = sum(1 for t in stable if t["outcomes"][c])
        lo, hi = binomial_interval(k, m)
        summary[c] = {"claim": CLAIMS[c][0], "holds": k, "n": m, "fraction": k / m if m else float("nan"),
                      "interval95": [lo, hi], "interval_method": "Clopper-Pearson (exact)"}  # fmt: skip
    return {"n": n, "unstable_twins": n - m, "seed": seed, "unknowns": space.describe(), "fixed": fixed, "runs": runs,
            "dead_time_increment": DEAD_TIME_INCREMENT, "claims": summary, "twins": twins}  # fmt: skip


def claims_table(summary: Mapping[str, Mapping[str, Any]]) -> str:
    """The claims as a text table: claim, holds in k/N, fraction, 95 % interval."""
    lines = [f"{'claim':<56}{'holds':>9}{'fraction':>10}   95 % interval (Clopper-Pearson)"]
    for c in summary.values():
        lo, hi = c["interval95"]
        lines.append(f"{c['claim']:<56}{str(c['holds']) + '/' + str(c['n']):>9}{c['fraction']:>10.2f}"
                     f"   [{lo:.2f}, {hi:.2f}]")  # fmt: skip
    return "\n".join(lines)
