"""Calibration of the twin against the paper's robot: fit the unknowns (:mod:`admitgym.sim.unknowns`) within
their ranges to Fig. 6 and Table 3, then predict Tables 2 and 4 with no further fitting.

Fitted signals (:data:`FIT_SIGNALS`, 12): from Fig. 6(c, d), the dead time between v and v_r (the paper:
"approximately 6 ms") and the slope of v_r's ramp (A* = 10 rad/s^2), both measured on the twin by a speedJ
step (:func:`admitgym.sim.step_response.speedj_step`); from Table 3 (Experiment II, "from t = 1.58 s to 4.0 s";
the twin: from its first contact to 4.0 s), the std of q, v, a, j and f_c with cN and with cP.
Predicted signals (:data:`PREDICT_SIGNALS`, 22): Table 2 (Experiment I, period B) q, v, a, j, f_c with cN and
cP; Table 4 (Experiment III, "from t = 0 s to 13 s") the 15 Hz high-pass f_c of joints 0-5 with cN and cP.

The twin's value of a signal is the arithmetic mean of its statistic over the noise seeds (the same seeds for
every candidate, so the objective is a deterministic function of the parameters). The error of a signal is
the natural log ratio log(twin / paper); the objective is the mean of its square over :data:`FIT_SIGNALS`.
A statistic that is NaN or <= 0 counts as a log ratio of :data:`PENALTY`, and so does every signal of a
candidate whose integration diverged in any of its runs (MuJoCo's bad-acceleration warning).
Parameters marked ``calibrate: false`` in the config (the hand's: neither Fig. 6 nor Table 3 sees a hand)
are held at the shipped values.

The search: ``scipy.optimize.differential_evolution`` on the unit cube of the unknowns (each coordinate mapped
through its distribution), a Latin-hypercube initial population whose first member is the shipped twin, no
polishing, at most ``budget`` candidate evaluations (one evaluation = the Fig. 6 step and Table 3's two
rollouts per noise seed).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from admitgym.errors import ConfigError
from admitgym.sim.metrics import SIGNALS
from admitgym.sim.paper import PAPER
from admitgym.sim.unknowns import Unknowns

#: Fig. 6(c, d): "a time delay of approximately 6 ms between v and v_r" with A* = 10 rad/s^2.
PAPER_FIG6 = {"dead_time": 0.006, "ramp_slope": 10.0}
CONTROLLERS = ("cN", "cP")
FIT_SIGNALS = ("fig6.dead_time", "fig6.ramp_slope", *(f"table3.{c}.{s}" for c in CONTROLLERS for s in SIGNALS))
PREDICT_SIGNALS = (
    *(f"table2.{c}.{s}" for c in CONTROLLERS for s in SIGNALS),
    *(f"table4.{c}.f_c_hp{i}" for c in CONTROLLERS for i in range(6)),
)
#: Sections of a scenario that describe the twin (written to a calibration); the others set up a run.
TWIN_SECTIONS = ("robot", "servo", "sensor", "world", "physics")
#: The log ratio of a missing statistic (NaN or <= 0): a factor e^5 (about 150) off.
PENALTY = 5.0
_TABLES = {"table2": "hand", "table3": "contact", "table4": "circle"}


def paper_values() -> dict[str, float]:
    """Every fitted and predicted signal's value in the paper (flat keys as in :data:`FIT_SIGNALS`)."""
    out = {f"fig6.{k}": v for k, v in PAPER_FIG6.items()}
    for table, exp in _TABLES.items():
        for c in CONTROLLERS:
            for s, v in PAPER[exp][c].items():
                if isinstance(v, list):
                    out.update({f"{table}.{c}.{s}{i}": float(x) for i, x in enumerate(v)})
                else:
                    out[f"{table}.{c}.{s}"] = float(v)
    return out


def log_ratios(
    twin: Mapping[str, float], paper: Mapping[str, float], keys: Sequence[str], missing: float = PENALTY
) -> dict[str, float]:
    """{key: log(twin / paper)}; ``missing`` (the objective's PENALTY, NaN in reports) for a twin value that
    is missing, NaN or <= 0."""
    out = {}
    for k in keys:
        x = twin.get(k, float("nan"))
        out[k] = math.log(x / paper[k]) if x == x and x > 0 else missing
    return out


def objective(twin: Mapping[str, float], paper: Mapping[str, float], keys: Sequence[str] = FIT_SIGNALS) -> float:
    """The mean squared log ratio twin / paper over ``keys`` (0 when the twin equals the paper)."""
    r = log_ratios(twin, paper, keys)
    return float(np.mean([v * v for v in r.values()]))


def _flat(table: str, stats: Mapping[str, Mapping[str, Any]]) -> dict[str, float]:
    out = {}
    for c, st in stats.items():
        if table == "table4":
            out.update({f"table4.{c}.f_c_hp{i}": float(x) for i, x in enumerate(st["f_c_hp"])})
        else:
            out.update({f"{table}.{c}.{s}": float(st[s]) for s in SIGNALS})
    return out


def twin_values(
    overrides_by_scenario: Callable[[str], Mapping[str, Any]], seeds: Sequence[int], tables: Sequence[str]
) -> dict[str, float]:
    """The twin's signals of ``tables`` ("fig6", "table2", "table3", "table4"), each the mean over ``seeds``.

    ``overrides_by_scenario(name)`` gives the overrides of the scenario ``name`` ("default" for Fig. 6's step).
    """
    from admitgym.sim.ensemble import unstable
    from admitgym.sim.metrics import table_stats
    from admitgym.sim.rollout import run_scenario
    from admitgym.sim.scenario import load_scenario
    from admitgym.sim.step_response import speedj_step
    from admitgym.sim.twin import Twin

    out: dict[str, float] = {}
    diverged = False
    if "fig6" in tables:
        step = speedj_step(overrides_by_scenario("default"))
        out.update({"fig6.dead_time": step.dead_time, "fig6.ramp_slope": step.ramp_slope})
        diverged |= step.diverged
    for table in tables:
        if table == "fig6":
            continue
        exp = _TABLES[table]
        sc = load_scenario(exp, overrides_by_scenario(exp))
        twin = Twin(sc)
        per_seed = []
        for s in seeds:
            st = {}
            for c in CONTROLLERS:
                st[c] = table_stats(run_scenario(sc, None, c, seed=s, twin=twin))
                diverged |= unstable(twin)
            per_seed.append(_flat(table, st))
        out.update({k: float(np.mean([p[k] for p in per_seed])) for k in per_seed[0]})
    if diverged:  # MuJoCo reset a diverged run: its statistics are not the arm's
        return {k: float("nan") for k in out}
    return out


class Candidate:
    """The twin at a point of the unknowns' unit cube: its overrides per scenario (picklable, for workers)."""

    def __init__(self, unknowns: Unknowns, fixed: Mapping[str, Any], u: Sequence[float]) -> None:
        self.unknowns, self.fixed = unknowns, dict(fixed)
        self.values = unknowns.values(u)

    def overrides(self, name: str) -> dict[str, Any]:
        from admitgym.sim.scenario import load_scenario, make_scenario

        sc = make_scenario().with_overrides(self.fixed) if name == "default" else load_scenario(name, self.fixed)
        return {**self.fixed, **self.unknowns.overrides(self.values, sc)}


class Objective:
    """u -> the fit objective (module docstring) of the twin at u; picklable for a process pool."""

    def __init__(self, unknowns: Unknowns, fixed: Mapping[str, Any], seeds: Sequence[int]) -> None:
        self.unknowns, self.fixed, self.seeds = unknowns, dict(fixed), list(seeds)
        self.paper = paper_values()

    def __call__(self, u: np.ndarray) -> float:
        cand = Candidate(self.unknowns, self.fixed, u)
        return objective(twin_values(cand.overrides, self.seeds, ("fig6", "table3")), self.paper)


class _Map:
    """A map for differential_evolution's ``workers``: a process pool (or in process) with a progress bar."""

    def __init__(self, workers: int, total: int, progress: bool) -> None:
        import sys

        from tqdm import tqdm

        self.bar = tqdm(total=total, desc="calibrate", unit="twin", file=sys.stderr, disable=not progress,
                        dynamic_ncols=True)  # fmt: skip
        self.pool = None
        if workers > 1:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn"))
        self.best = math.inf

    def __call__(self, fn: Callable, items: Any) -> list[float]:
        items = list(items)
        out = []
        it = map(fn, items) if self.pool is None else self.pool.map(fn, items)
        for y in it:
            out.append(y)
            self.best = min(self.best, y)
            self.bar.set_postfix(best=f"{self.best:.3g}", refresh=False)
            self.bar.update(1)
        return out

    def close(self) -> None:
        self.bar.close()
        if self.pool is not None:
            self.pool.shutdown()


def population_size(budget: int, d: int) -> int:
    """The population of the search: about a sixth of the budget, between 5 and 4 per fitted parameter."""
    return max(5, min(4 * d, budget // 6))


def start_point(unknowns: Unknowns, fixed: Mapping[str, Any]) -> np.ndarray:
    """The shipped twin's values (scale factors 1) on the unit cube, clipped to the ranges."""
    from admitgym.sim.scenario import make_scenario

    sc = make_scenario().with_overrides(fixed)
    u = []
    for p in unknowns.parameters:
        v = 1.0 if p.scale else sc.get(p.key)
        u.append(p.unit(v[p.joint] if p.joint is not None else v[0] if isinstance(v, list) else v))
    return np.asarray(u)


def calibrate(
    unknowns: Unknowns,
    fixed: Mapping[str, Any] | None = None,
    budget: int = 200,
    seeds: Sequence[int] = (0, 1, 2),
    seed: int = 0,
    workers: int = 1,
    progress: bool = True,
) -> dict[str, Any]:
    """Fit (module docstring), then predict. ``fixed``: dotted overrides held for every candidate (a user's
    identify calibration, ``--set``); an unknown whose key is fixed is not fitted."""
    from scipy.optimize import differential_evolution
    from scipy.stats import qmc

    fixed = dict(fixed or {})
    space = unknowns.without(list(fixed)).fitted()
    d = len(space.parameters)
    if budget < 5:
        raise ConfigError(f"--budget {budget}: the search needs at least 5 twin evaluations")
    if d == 0:
        raise ConfigError("every unknown is fixed: nothing to fit")
    size = population_size(budget, d)
    generations = budget // size - 1
    rng = np.random.default_rng(seed)
    init = qmc.LatinHypercube(d, seed=rng).random(size)
    init[0] = start_point(space, fixed)
    fn = Objective(space, fixed, seeds)
    pmap = _Map(workers, size * (generations + 1), progress)
    try:
        res = differential_evolution(fn, [(0.0, 1.0)] * d, init=init, maxiter=generations, popsize=1, seed=rng,
                                     polish=False, updating="deferred", workers=pmap)  # fmt: skip
    finally:
        pmap.close()
    best = Candidate(space, fixed, res.x)
    paper = paper_values()
    fitted = twin_values(best.overrides, seeds, ("fig6", "table3"))
    predicted = twin_values(best.overrides, seeds, ("table2", "table4"))
    nan = float("nan")
    fit_err = log_ratios(fitted, paper, FIT_SIGNALS, nan)
    pred_err = log_ratios(predicted, paper, PREDICT_SIGNALS, nan)
    from admitgym.sim.scenario import make_scenario

    twin_fixed = {k: v for k, v in fixed.items() if k.split(".")[0] in TWIN_SECTIONS}
    return {
        "unknowns": space,
        "values": best.values,
        "overrides": {**twin_fixed, **space.overrides(best.values, make_scenario().with_overrides(fixed))},
        "fixed": twin_fixed,
        "run_settings": {k: v for k, v in fixed.items() if k not in twin_fixed},
        "objective": float(res.fun),
        "evaluations": int(res.nfev),
        "population": size,
        "generations": generations,
        "twin": {**fitted, **predicted},
        "paper": {k: paper[k] for k in FIT_SIGNALS + PREDICT_SIGNALS},
        "fit_error": fit_err,
        "prediction_error": pred_err,
        "fit_rms": math.sqrt(float(np.mean([v * v for v in fit_err.values()]))),
        "prediction_rms": math.sqrt(float(np.mean([v * v for v in pred_err.values()]))),
    }
