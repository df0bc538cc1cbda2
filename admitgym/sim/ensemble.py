"""The paper's claims over the twin's unknowns: N plausible twins drawn from ``configs/twin/ensemble.yaml``,
each run on S noise seeds, each claim evaluated per twin and seed, and two statistics per claim over the twins.

Each twin is one draw of the unknowns (:mod:`admitgym.sim.unknowns`); it runs on S noise seeds (the current
noise of every rollout), the same S seeds for every twin. Draws and seeds come from
``numpy.random.default_rng(seed)``: first the unit-cube points (Latin hypercube by default, see the config's
``sampling``), then the S noise seeds.

Per twin and seed, with the twin's dead time D (``servo.dead_time``), the runs (:data:`RUNS`) are:

- ``contact``: Experiment II at D, cN and cP; ``hand``: Experiment I at D, cN and cP;
  ``circle``: Experiment III at D, cN and cP;
- ``contact_plus``: Experiment II at D + 6 ms, cN; ``contact_zero``: Experiment II at dead time 0, cN and cP.

One run serves every claim that needs it (``contact`` serves (a), (b) Table 3 and (c)). The claims
(:data:`CLAIMS`), each a function of those runs' statistics (:func:`evaluate_claims`):

- ``bounce``: (a) cN bounces where cP holds: in ``contact``, cN has at least one bounce and cP none. A bounce
  is a separation (no contact after the first contact) of at least ``min_gap`` (default 10 ms = 5 ticks,
  :func:`~admitgym.sim.metrics.bounces`); the stats keep every separation's length (``contact_gaps``, ticks)
  so that the claim can be recomputed for another ``min_gap``.
- ``lower_table2`` / ``lower_table3`` / ``lower_table4``: (b) per table: cP's statistic is strictly lower than
  cN's on every signal of the table: Table 2 = ``hand`` q, v, a, j, f_c; Table 3 = ``contact`` q, v, a, j,
  f_c; Table 4 = ``circle`` 15 Hz high-pass f_c of each of the six joints. ``lower_all``: all three at once.
- ``dead_time_growth``: (c) cN's vibration grows with dead time: V(0) < V(D) < V(D + 6 ms), where V is
  the contact vibration of :func:`~admitgym.sim.metrics.evaluate_rollout` (std of the 15 Hz high-pass f_c of
  joint 0 from first contact to 4 s) of cN in ``contact_zero``, ``contact`` and ``contact_plus``.
- ``no_bounce_without_dead_time``: (d) in ``contact_zero``, neither cN nor cP bounces (same bounce).

A statistic that is NaN (an empty window) makes the comparison false.

Per twin i and claim c, p_ic is the fraction of the twin's S seeds in which c holds. Per claim
(:func:`summarise`):

- the mean of p_ic over the valid twins, with a 95 % percentile bootstrap interval that resamples twins
  (:func:`bootstrap_mean_interval`, ``scipy.stats.bootstrap``, 9999 resamples, seeded by ``seed``);
- the number of valid twins with p_ic >= 0.5 (the claim holds on at least half of the seeds; 2 of 4
  counts), with Clopper-Pearson's exact 95 % interval (:func:`binomial_interval`, ``scipy.stats.binomtest``).

Valid twins. A twin is left out of both statistics, counted and listed, when on any seed:

- its integration blew up in a run (MuJoCo's bad-acceleration warning, :func:`unstable`): ``"unstable"``,
  "diverged"; its statistics describe MuJoCo's reset, not the arm;
- or a run is physically unstable without that warning (:func:`physical_flags`, thresholds in the config's
  ``validity``): a joint at its torque cap on more than ``max_saturated_fraction`` of the ticks, or in the
  circle the end effector on average more than ``anchor_distance_radii`` circle radii (at least
  ``anchor_distance_floor``) from the hand's anchor, or a hand force above ``max_hand_force``:
  ``"physically_unstable"`` (counted only for twins that did not diverge).
"""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from admitgym.sim.metrics import SIGNALS
from admitgym.sim.unknowns import Unknowns

#: Added to the twin's dead time for claim (c), s (12 physics steps of 0.5 ms).
DEAD_TIME_INCREMENT = 0.006
#: The control period: one tick of the rollouts' per-tick series, s.
TICK = 0.002
#: Noise seeds per twin unless told otherwise.
SEEDS_PER_TWIN = 4
#: Resamples of the bootstrap interval of the mean p.
BOOTSTRAP_RESAMPLES = 9999
BOOTSTRAP_METHOD = "percentile"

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


@dataclass(frozen=True)
class Settings:
    """The claims' and the validity checks' settings (the config's ``claims`` and ``validity``)."""

    bounce_min_gap: float = 0.010  # s: a separation this long or longer after first contact is a bounce
    max_saturated_fraction: float = 0.05  # of the ticks with any joint at its torque cap, per run
    anchor_distance_radii: float = 3.0  # circle: mean |ee - anchor| above this many radii ...
    anchor_distance_floor: float = 0.10  # ... and above this, m
    max_hand_force: float = 300.0  # N, largest hand force of a run

    @property
    def min_gap_ticks(self) -> int:
        return max(1, round(self.bounce_min_gap / TICK))

    def to_dict(self) -> dict[str, float]:
        return {**asdict(self), "bounce_min_gap_ticks": self.min_gap_ticks}


_SECTIONS = {"claims": ("bounce_min_gap",),
             "validity": ("max_saturated_fraction", "anchor_distance_radii", "anchor_distance_floor",
                          "max_hand_force")}  # fmt: skip


def load_settings(path: str | Path | None = None, **overrides: float | None) -> Settings:
    """The ``claims`` and ``validity`` sections of an ensemble config (default configs/twin/ensemble.yaml;
    missing sections or keys keep :class:`Settings`' defaults), then ``overrides`` that are not None."""
    from admitgym.configio import read_yaml
    from admitgym.errors import ConfigError
    from admitgym.sim.unknowns import DEFAULT_ENSEMBLE

    path = Path(path) if path else DEFAULT_ENSEMBLE
    data = read_yaml(path, "twin ensemble config") or {}
    values: dict[str, float] = {}
    for section, keys in _SECTIONS.items():
        sec = data.get(section) or {}
        if not isinstance(sec, Mapping):
            raise ConfigError(f"{path}: {section}: expected a mapping")
        for k, v in sec.items():
            if k not in keys:
                raise ConfigError(f"{path}: {section}.{k}: unknown setting (expected one of {list(keys)})")
            values[k] = v
    values.update({k: v for k, v in overrides.items() if v is not None})
    for k, v in values.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0:
            raise ConfigError(f"{path}: {k}: expected a positive number, got {v!r}")
        values[k] = float(v)
    return Settings(**values)


def binomial_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Clopper-Pearson's exact interval of a proportion k/n (``binomtest(k, n).proportion_ci(method="exact")``);
    (0, 1) when n = 0."""
    if n == 0:
        return 0.0, 1.0
    from scipy.stats import binomtest

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="exact")
    return float(ci.low), float(ci.high)


def bootstrap_mean_interval(
    x: Sequence[float], seed: int = 0, confidence: float = 0.95, n_resamples: int = BOOTSTRAP_RESAMPLES
) -> tuple[float, float]:
    """The percentile bootstrap interval of the mean of ``x`` (resampling its elements, the twins):
    ``scipy.stats.bootstrap`` seeded by ``seed``. [m, m] when every element is m; (NaN, NaN) for fewer than 2."""
    x = np.asarray(x, dtype=float)
    if x.size < 2:
        return float("nan"), float("nan")
    if np.all(x == x[0]):
        return float(x[0]), float(x[0])
    from scipy.stats import bootstrap

    res = bootstrap((x,), np.mean, n_resamples=n_resamples, confidence_level=confidence,
                    method=BOOTSTRAP_METHOD, rng=np.random.default_rng(seed))  # fmt: skip
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def _lower(cp: Sequence[float], cn: Sequence[float]) -> bool:
    return bool(all(a < b for a, b in zip(cp, cn)))  # NaN compares false


def _bounces(stats: Mapping[str, Any], min_gap_ticks: int) -> int:
    return sum(1 for g in stats["contact_gaps"] if g >= min_gap_ticks)


def evaluate_claims(
    stats: Mapping[str, Mapping[str, Mapping[str, Any]]], min_gap_ticks: int = Settings().min_gap_ticks
) -> dict[str, bool | None]:
    """{claim: holds} from one twin's ``{run: {controller: stats}}`` on one seed (stats as :func:`run_twin`
    records them: :func:`~admitgym.sim.metrics.table_stats` plus ``vibration`` and ``contact_gaps``); a bounce
    is a separation of at least ``min_gap_ticks``. A claim whose runs are missing is None."""

    def has(runs: Sequence[str]) -> bool:
        return all(r in stats for r in runs)

    out: dict[str, bool | None] = {c: None for c in CLAIMS}
    if has(("contact",)):
        c = stats["contact"]
        out["bounce"] = _bounces(c["cN"], min_gap_ticks) > 0 and _bounces(c["cP"], min_gap_ticks) == 0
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
        out["no_bounce_without_dead_time"] = all(_bounces(z[k], min_gap_ticks) == 0 for k in ("cN", "cP"))
    return out


def physical_flags(
    phys: Mapping[str, float | None], settings: Settings, circle_radius: float | None = None
) -> list[str]:
    """Why a run is physically unstable (empty: it is not), from its
    :func:`~admitgym.sim.metrics.physical_stats`. ``circle_radius`` (m): the run is the circle, whose mean
    end-effector-to-anchor distance is checked (in the hand's push and hold the anchor is offset by design:
    the grasp keeps the force continuous, F / grasp_stiffness, up to about 0.2 m at 500 N/m). NaN fails."""

    def above(x: float | None, bound: float) -> bool:
        return x is not None and not x <= bound

    out = []
    sat = phys["saturated_fraction"]
    if above(sat, settings.max_saturated_fraction):
        out.append(f"torque cap on {100 * sat:.0f} % of ticks")
    if circle_radius is not None:
        bound = max(settings.anchor_distance_radii * circle_radius, settings.anchor_distance_floor)
        d = phys.get("anchor_distance_mean")
        if above(d, bound):
            out.append(f"mean end effector to anchor {d:.3f} m > {bound:.3f} m")
    f = phys.get("hand_force_max")
    if above(f, settings.max_hand_force):
        out.append(f"hand force {f:.0f} N > {settings.max_hand_force:g} N")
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
    """One twin on one noise seed: every run its claims need, ``{"stats": {run: {controller: stats}},
    "claims": {...}, "dead_times", "diverged": [run.ctrl], "physically_unstable": {run.ctrl: [reason]}}``.

    ``job``: ``unknowns``, ``values`` ({label: value}), ``fixed`` (overrides), ``seed`` (noise), ``runs``,
    optional ``settings`` (:class:`Settings`).
    """
    from admitgym.sim.metrics import bounces, evaluate_rollout, physical_stats, separations, table_stats
    from admitgym.sim.rollout import run_scenario
    from admitgym.sim.twin import Twin

    settings = job.get("settings") or Settings()
    scenarios = twin_scenarios(job["unknowns"], job["values"], job["fixed"], job["runs"])
    stats: dict[str, dict[str, Any]] = {}
    diverged, physical = [], {}
    for run, sc in scenarios.items():
        stats[run] = {}
        twin = Twin(sc, seed=job["seed"])
        circle = sc.get("world.hand.circle_radius") if sc.get("world.hand.path") == "circle" else None
        for ctrl in RUNS[run][1]:
            r = run_scenario(sc, None, ctrl, seed=job["seed"], twin=twin)
            if unstable(twin):
                diverged.append(f"{run}.{ctrl}")
            hand = sc.get("world.hand.path") != "none"
            phys = physical_stats(r.saturated, r.ee if hand else None, r.anchor if hand else None,
                                  r.hand_force if hand else None)  # fmt: skip
            flags = physical_flags(phys, settings, circle)
            if flags:
                physical[f"{run}.{ctrl}"] = flags
            stats[run][ctrl] = {**table_stats(r), "vibration": evaluate_rollout(r)["vibration"],
                                "contact_gaps": separations(r.contact),
                                "bounces": bounces(r.contact, settings.min_gap_ticks), **phys}  # fmt: skip
    dead_times = {run: sc.get("servo.dead_time") for run, sc in scenarios.items()}
    return {"stats": stats, "claims": evaluate_claims(stats, settings.min_gap_ticks), "dead_times": dead_times,
            "diverged": diverged, "physically_unstable": physical}  # fmt: skip


def pool_map(
    fn: Callable[[Any], Any], items: Sequence[Any], workers: int, desc: str, progress: bool = True, unit: str = "twin"
) -> list:
    """``[fn(x) for x in items]`` over a process pool of ``workers`` (in process for 1), in order, with a tqdm
    progress bar on stderr."""
    from tqdm import tqdm

    bar = tqdm(total=len(items), desc=desc, unit=unit, file=sys.stderr, disable=not progress, dynamic_ncols=True)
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


def summarise(p: Sequence[Mapping[str, float]], claims: Sequence[str], seed: int = 0) -> dict[str, dict[str, Any]]:
    """Per claim, over the valid twins' ``p`` ({claim: p_ic}): the mean p with its bootstrap interval
    (resampling twins, seeded by ``seed``, the same resamples for every claim) and the twins with p >= 0.5
    with Clopper-Pearson's interval (``holds``, ``n``, ``fraction``, ``interval95``, as before seeds)."""
    m = len(p)
    out = {}
    for c in claims:
        x = np.array([t[c] for t in p], dtype=float)
        k = int(np.sum(x >= 0.5))
        lo, hi = binomial_interval(k, m)
        blo, bhi = bootstrap_mean_interval(x, seed)
        out[c] = {"claim": CLAIMS[c][0], "holds": k, "n": m, "fraction": k / m if m else float("nan"),
                  "interval95": [lo, hi], "interval_method": "Clopper-Pearson (exact), twins with p >= 0.5",
                  "mean_p": float(x.mean()) if m else float("nan"), "mean_p_interval95": [blo, bhi],
                  "mean_p_interval_method": f"bootstrap over twins ({BOOTSTRAP_METHOD}, "
                                            f"{BOOTSTRAP_RESAMPLES} resamples, seed {seed})"}  # fmt: skip
    return out


def lean(flagged: Sequence[Mapping[str, Any]], others: Sequence[Mapping[str, Any]], labels: Sequence[str]) -> list:
    """[(label, mean unit coordinate of ``flagged``, of ``others``)] sorted by the largest difference first:
    which way a set of twins leans in the unit cube of the draws (0.5 is the middle of every range)."""
    if not flagged:
        return []
    a = np.mean([t["unit"] for t in flagged], axis=0)
    b = np.mean([t["unit"] for t in others], axis=0) if others else np.full(len(labels), np.nan)
    rows = [(lab, float(x), float(y)) for lab, x, y in zip(labels, a, b)]
    return sorted(rows, key=lambda r: -abs(r[1] - (r[2] if r[2] == r[2] else 0.5)))


def run_ensemble(
    unknowns: Unknowns,
    n: int,
    seed: int = 0,
    fixed: Mapping[str, Any] | None = None,
    workers: int = 1,
    claims: Sequence[str] | None = None,
    progress: bool = True,
    seeds_per_twin: int = SEEDS_PER_TWIN,
    settings: Settings | None = None,
) -> dict[str, Any]:
    """N twins on S = ``seeds_per_twin`` common noise seeds, their claims and both statistics of each claim
    (see the module docstring).

    ``fixed``: dotted overrides applied to every twin; an unknown whose key is fixed is not drawn.
    Returns ``{"n", "seeds_per_twin", "noise_seeds", "seed", "unknowns", "fixed", "settings",
    "claims": {claim: {...}}, "twins": [...], "diverged_twins", "physically_unstable_twins", ...}``.
    """
    from admitgym.sim.scenario import make_scenario

    settings = settings or Settings()
    fixed = dict(fixed or {})
    space = unknowns.without(list(fixed))
    claims = list(CLAIMS) if claims is None else list(claims)
    runs = sorted({r for c in claims for r in CLAIMS[c][1]}, key=list(RUNS).index)
    rng = np.random.default_rng(seed)
    ref = make_scenario().with_overrides({k: v for k, v in fixed.items() if k.startswith("physics.")})
    u, values = space.draw(n, rng, ref)
    noise_seeds = [int(s) for s in rng.integers(0, 2**31 - 1, size=seeds_per_twin)]
    jobs = [{"unknowns": space, "values": v, "fixed": fixed, "seed": s, "runs": runs, "settings": settings}
            for v in values for s in noise_seeds]  # fmt: skip
    results = pool_map(run_twin, jobs, workers, "twins x seeds", progress, unit="run")
    twins = []
    for i, v in enumerate(values):
        res = results[i * seeds_per_twin : (i + 1) * seeds_per_twin]
        diverged = sorted({f"seed {s}: {x}" for s, r in zip(noise_seeds, res) for x in r["diverged"]})
        physical = {f"seed {s}: {k}": f for s, r in zip(noise_seeds, res) for k, f in r["physically_unstable"].items()}
        outcomes = [{c: r["claims"][c] for c in claims} for r in res]
        p = {c: float(np.mean([bool(o[c]) for o in outcomes])) for c in claims}
        twins.append({"index": i, "noise_seeds": noise_seeds, "unit": [float(x) for x in u[i]], "parameters": v,
                      "unstable": bool(diverged), "diverged_runs": diverged,
                      "physically_unstable": bool(physical), "physically_unstable_runs": physical,
                      "valid": not diverged and not physical, "dead_times": res[0]["dead_times"],
                      "p": p, "outcomes": {c: p[c] >= 0.5 for c in claims},
                      "outcomes_per_seed": outcomes, "stats_per_seed": [r["stats"] for r in res]})  # fmt: skip
    valid = [t for t in twins if t["valid"]]
    summary = summarise([t["p"] for t in valid], claims, seed)
    diverged_idx = [t["index"] for t in twins if t["unstable"]]
    physical_idx = [t["index"] for t in twins if t["physically_unstable"] and not t["unstable"]]
    flagged = [twins[i] for i in physical_idx]
    return {"n": n, "seeds_per_twin": seeds_per_twin, "noise_seeds": noise_seeds, "valid_twins": len(valid),
            "unstable_twins": n - len(valid), "diverged_twins": diverged_idx,
            "physically_unstable_twins": physical_idx,
            "physically_unstable": [{"index": t["index"], "parameters": t["parameters"], "unit": t["unit"],
                                     "runs": t["physically_unstable_runs"]} for t in flagged],
            "physically_unstable_lean": [{"parameter": lab, "mean_unit_flagged": a, "mean_unit_valid": b}
                                         for lab, a, b in lean(flagged, valid, space.labels)],
            "seed": seed, "unknowns": space.describe(), "fixed": fixed, "runs": runs, "settings": settings.to_dict(),
            "dead_time_increment": DEAD_TIME_INCREMENT, "claims": summary, "twins": twins}  # fmt: skip


def _iv(lo: float, hi: float) -> str:
    return "n/a" if lo != lo else f"[{lo:.2f}, {hi:.2f}]"


def claims_table(summary: Mapping[str, Mapping[str, Any]]) -> str:
    """The claims as a text table: claim; mean p over twins with its bootstrap interval; twins with p >= 0.5
    (k/N, fraction) with its Clopper-Pearson interval."""
    lines = [f"{'claim':<56}{'mean p':>7}  {'95 % bootstrap':<14}{'p>=0.5':>8}{'fraction':>10}   "
             "95 % Clopper-Pearson"]  # fmt: skip
    for c in summary.values():
        mp = c.get("mean_p", float("nan"))
        lines.append(f"{c['claim']:<56}{('n/a' if mp != mp else f'{mp:.2f}'):>7}  "
                     f"{_iv(*c.get('mean_p_interval95', (float('nan'),) * 2)):<14}"
                     f"{str(c['holds']) + '/' + str(c['n']):>8}{c['fraction']:>10.2f}   "
                     f"{_iv(*c['interval95'])}")  # fmt: skip
    return "\n".join(lines)


def invalid_footer(result: Mapping[str, Any], max_lean: int = 4) -> str:
    """The table's footer: diverged and physically unstable twins, each with its reasons and parameters, and
    which way the physically unstable ones lean (empty string when every twin is valid)."""
    n = result["n"]
    lines = []
    if result["diverged_twins"]:
        lines.append(f"{len(result['diverged_twins'])} of {n} twins diverged in MuJoCo (bad acceleration) and are "
                     f"left out: {result['diverged_twins']}")  # fmt: skip
    flagged = result["physically_unstable"]
    if flagged:
        lines.append(f"{len(flagged)} of {n} twins are physically unstable (no MuJoCo warning) and are left out:")
        for t in flagged:
            reasons = "; ".join(f"{k}: {', '.join(v)}" for k, v in list(t["runs"].items())[:2])
            more = f" (+{len(t['runs']) - 2} runs)" if len(t["runs"]) > 2 else ""
            lines.append(f"  twin {t['index']}: {reasons}{more}")
            lines.append("    " + ", ".join(f"{k}={v:.3g}" for k, v in t["parameters"].items()))
        rows = result["physically_unstable_lean"][:max_lean]
        if rows:
            lines.append(f"  they lean towards (mean unit coordinate, {len(flagged)} flagged vs the valid twins; "
                         "a parameter their runs do not use can lean by chance): "
                         + "; ".join(f"{r['parameter']} {r['mean_unit_flagged']:.2f} vs {r['mean_unit_valid']:.2f}"
                                     for r in rows))  # fmt: skip
    return "\n".join(lines)
