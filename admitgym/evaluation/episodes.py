"""Evaluating a profile against the paper's Table 1 and cN on the same contexts, twins and seeds.

Each episode is one full scenario rollout in the twin. The three controllers of a comparison run on the same
context, the same drawn twin and the same sensor-noise seed (common random numbers), so their differences
are the controllers' alone:

- ``profile``: cP with the profile's limiter parameters (joint 0's set is used for every joint of a
  six-joint scenario when the profile controls one joint);
- ``paper``: cP with Table 1's limiter (J, Js, Jy, H, P) on the profile's own admittance and limits (M, B, K, V,
  A, T) (:func:`reference_params`), so profile and reference share the ideal admittance of eq. (5) and every
  ratio compares limiters only (a profile cannot gain "lag" by changing M, B, K);
- ``cN``: the same reference with the simple jerk limiter J = [-J, J].

Plan (:func:`plan_episodes`): by default a context set (``heldout``, ``train``, ``extrapolate``) is run over its
whole grid (scenarios without a pole drop the pole's stiffness from it) times ``seeds`` replicates, each with
its own noise seed, on drawn twins (the unknowns: friction, gear, armature, noise, the hand). A held-out set
(any but ``train``) draws its own twins, apart from the 8 training ones: ``unknowns.heldout_twins`` (16) drawn
with ``unknowns.heldout_seed`` (1) of the environment config; ``train`` uses the training twins. The replicates
of context number i (in the grid order) run on the distinct twins ``default_rng([seed, i]).permutation(n)
[:seeds]``: random, reproducible, not tied to the grid's order. So the per-context mean mixes twins, and the
intervals are over contexts, with replicates on 16 twins drawn apart from training: they carry the contexts'
variation, the noise and the variation among those 16 twins, conditional on those 16 (not on the whole
ensemble).

Statistics (:func:`evaluate`), **one aggregation rule**, the same the tuning reward uses: per episode the
log-ratio ln(profile / Table 1) of a metric (floored as in :mod:`admitgym.envs.scoring`); per context the mean
over its replicates; for the set the mean over contexts, reported as its exponential (the geometric-mean
ratio, ``ratio_*``) with a 95 % bootstrap interval that resamples contexts (``scipy.stats.bootstrap``,
percentile method, 2000 resamples, seeded). Counts (contact losses, violations) are paired differences:
profile minus Table 1, the total over the set with the same bootstrap over contexts. Absolute figures
(``vibration`` ... ) are plain means over the episodes.

Episodes on which the twin is physically unstable (Table 1 or cN at a torque cap on more than 5 % of the ticks,
the ensemble's saturation threshold) are left out and counted (:func:`evaluate`); so far only the six-joint
circle meets them (held-out twin 6 at its 0.25 kg contexts: docs/circle-per-joint.md).

The dead zone F and the speedJ acceleration A* are the scenario's (the profile's own F is for deployment).

Execution (:func:`run_jobs`): the jobs go in chunks of episodes of one scenario (:func:`plan_chunks`), each chunk
one task of a worker process or of ``map_fn``; per chunk each episode's twin is built once and serves its three
controllers, and the episodes step in lockstep on the batched twin (:func:`admitgym.sim.batch.run_batch`), with
the metrics of one :func:`run_episode` per job, bit for bit.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from admitgym.control.params import SYMBOLS, LimiterParams
from admitgym.control.schedule import Schedule
from admitgym.envs.context import Context, context_set, load_env_config
from admitgym.sim.ensemble import Settings

SCENARIOS = ("contact", "hand", "circle")
CONTROLLERS = ("profile", "paper", "cN")
METRICS = (
    "vibration", "vibration_measured", "noise_floor", "responsiveness", "response", "impact_ratio", "settling_s",
    "force_iae_s", "lag_error", "tracking_lag_s", "gain", "contact_losses", "violations",
)  # fmt: skip
#: metrics compared with Table 1 as log-ratios: metric -> floor (None: the response's own floor)
RATIO_METRICS = {
    "vibration": 1e-3, "vibration_measured": 1e-3, "response": None, "impact_ratio": 1e-3, "settling_s": 0.02,
    "force_iae_s": 0.01, "lag_error": 1e-4,
}  # fmt: skip
COUNT_METRICS = ("contact_losses", "violations")
#: an episode is on a physically unstable twin when its references sat at a torque cap on more than this share of
#: the ticks (the ensemble's validity rule)
MAX_SATURATED_FRACTION = Settings().max_saturated_fraction
#: per-joint metrics compared with Table 1 joint by joint (scenarios with several controlled joints: the circle):
#: key in the episode metrics -> (name in the results, floor)
JOINT_METRICS = {
    "vibration_joints": ("vibration", 1e-3), "vibration_measured_joints": ("vibration_measured", 1e-3),
    "lag_error_joints": ("lag_error", 1e-4),
}  # fmt: skip
DEFAULT_SEEDS = 5
BOOTSTRAP_RESAMPLES = 2000


@dataclass(frozen=True)
class Episode:
    """One evaluation episode: a scenario, its overrides (dotted keys), the noise seed, the context it is a
    replicate of (``group``: the bootstrap resamples groups; empty: its own group), and the index of the drawn
    twin it runs on (``twin``; None: the scenario's nominal twin), the context set it was planned from
    (``context_set``: ``heldout``, ``train``, ``extrapolate`` or ``default``) and whether the plan ran that
    set's whole grid (``full_grid``)."""

    scenario: str
    overrides: tuple[tuple[str, Any], ...]
    seed: int
    group: str = ""
    twin: int | None = None
    context_set: str = "default"
    full_grid: bool = False

    def overrides_dict(self) -> dict[str, Any]:
        return dict(self.overrides)

    def key(self) -> str:
        return self.group or f"{self.scenario}:{self.seed}:{self.overrides}"


def _grid(cs: Any, scenario: str) -> list[Context]:
    """The grid of a context set for one scenario; without a pole its stiffness does not matter (one value)."""
    from dataclasses import replace

    from admitgym.sim.scenario import load_scenario

    grid = [c for c in cs.grid() if c.scenario == scenario]
    if load_scenario(scenario).config["world"]["pole"]:
        return grid
    seen, out = set(), []
    for c in grid:
        k = (c.dead_time, c.bandwidth_hz, c.payload)
        if k not in seen:
            seen.add(k)
            out.append(replace(c, stiffness_class=cs.classes[0], pole_stiffness=cs.stiffness[cs.classes[0]][0]))
    return out


def plan_episodes(
    scenarios: Iterable[str],
    episodes: int | None = None,
    contexts: str = "default",
    seed: int = 0,
    overrides: Mapping[str, Any] | None = None,
    env_config: str | None = None,
    seeds: int = DEFAULT_SEEDS,
    twins: bool = True,
    heldout_seed: int | None = None,
) -> list[Episode]:
    """The episodes of an evaluation.

    ``heldout_seed`` draws the held-out twins with that seed instead of the config's ``unknowns.heldout_seed``:
    a fresh draw of the same ranges, for a confirmation no earlier decision has seen.

    ``contexts="default"``: the scenario's own settings (plus ``overrides``), ``episodes`` (default 1) noise
    seeds seed .. seed+N-1. ``"heldout"``, ``"train"`` or ``"extrapolate"``: every context of that set's grid
    (or, with ``episodes``, that many drawn without replacement with ``numpy.random.default_rng(seed)``),
    each ``seeds`` times: the replicates of context number i run on the twins
    ``numpy.random.default_rng([seed, i]).permutation(n)[:seeds]`` of the n twins of :func:`plan_env`
    (``train``: the environment's training twins; other sets: the held-out twins, drawn apart from them;
    ``twins=False``: the nominal twin), with noise seed derived from the context, r and ``seed``; ``seeds``
    must not exceed n. ``overrides`` apply on top. Each episode records whether the plan is the set's whole grid
    (``full_grid``: ``episodes`` None).
    """
    from dataclasses import replace

    if episodes is not None and (int(episodes) != episodes or episodes < 1):
        raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
    if int(seeds) != seeds or seeds < 1:
        raise ValueError(f"seeds must be a positive integer, got {seeds!r}")
    overrides = dict(overrides or {})
    plan: list[Episode] = []
    for s in scenarios:
        if s not in SCENARIOS:
            raise ValueError(f"scenario must be one of {[*SCENARIOS, 'all']}, got {s!r}")
        if contexts == "default":
            for i in range(episodes or 1):
                plan.append(Episode(s, tuple(sorted(overrides.items())), seed + i))
            continue
        env = plan_env(contexts, s, env_config, heldout_seed)
        cs = context_set({**load_env_config(env_config), "scenarios": [s]}, contexts)
        n_twins = env.n_twins if twins else 0
        if int(seeds) > n_twins > 0:
            raise ValueError(
                f"seeds = {seeds}: the replicates of a context run on distinct twins, and the {contexts} "
                f"evaluation draws only {n_twins}"
            )
        grid = _grid(cs, s)
        if episodes is not None:
            if episodes > len(grid):
                raise ValueError(f"episodes = {episodes}: the {contexts} grid of {s} has only {len(grid)} contexts")
            rng = np.random.default_rng(seed)
            grid = [grid[i] for i in sorted(rng.choice(len(grid), int(episodes), replace=False))]
        for i, ctx in enumerate(grid):
            group = repr(ctx.key())
            drawn = np.random.default_rng([int(seed), i]).permutation(n_twins)[: int(seeds)] if n_twins else None
            for r in range(int(seeds)):
                twin = int(drawn[r]) if drawn is not None else None
                c = replace(ctx, twin=twin) if twin is not None else ctx
                ov = {**env.overrides_for(c), **c.overrides(), **overrides}
                noise = (c.seed() + 7919 * r + 104729 * int(seed)) % 2**32
                plan.append(Episode(s, tuple(sorted(ov.items())), noise, group, twin, contexts, episodes is None))
        env.close()
    return plan


def plan_env(contexts: str, scenario: str, env_config: str | None = None, heldout_seed: int | None = None) -> Any:
    """The environment whose twins an evaluation on ``contexts`` runs on: ``train``, the environment's own
    (training) twins; any other set, the held-out twins (``unknowns.heldout_twins`` drawn with
    ``unknowns.heldout_seed``, or ``heldout_seed`` if given: :func:`admitgym.envs.context.heldout_draw`), drawn
    apart from the training ones."""
    from admitgym.envs.context import heldout_draw
    from admitgym.envs.limiter_tuning import LimiterTuningEnv

    cfg = load_env_config(env_config)
    draw = None if contexts == "train" else heldout_draw(cfg)
    if draw is not None and heldout_seed is not None:
        if int(heldout_seed) == int(cfg["unknowns"]["seed"]):
            raise ValueError(f"heldout_seed = {heldout_seed} is the training twins' seed: that draw is not held out")
        draw = (draw[0], int(heldout_seed))
    return LimiterTuningEnv(
        config=env_config, context_set=contexts, scenarios=[scenario], episode_overrides={}, twin_draw=draw
    )


def _params_for(params: LimiterParams | Schedule, n_joints: int) -> LimiterParams | Schedule:
    """The parameters (or schedule) for a scenario with ``n_joints`` controlled joints: a profile of one joint
    is broadcast to every joint."""
    n = params.n_joints
    if n in (None, n_joints):
        return params
    if n == 1:
        return params.joint(0)
    raise ValueError(f"the profile has {n} joints but the scenario controls {n_joints}")


def run_episode(episode: Episode, params: LimiterParams | Schedule, variant: str) -> dict[str, Any]:
    """Metrics of one episode (see ``admitgym.sim.metrics.evaluate_rollout``)."""
    from admitgym.envs.scoring import episode_metrics
    from admitgym.sim.rollout import run_scenario
    from admitgym.sim.scenario import load_scenario

    scenario = load_scenario(episode.scenario, episode.overrides_dict())
    n = len(scenario.config["controller"]["joints"])
    rollout = run_scenario(scenario, _params_for(params, n), variant=variant, seed=episode.seed)
    return episode_metrics(rollout)


def _run_job(job: tuple) -> dict[str, Any]:
    return run_episode(job[0], job[2], job[3])


def batch_rounds(
    chunk: list[tuple[int, tuple]],
    key: Callable[[tuple], Any],
    scenario_of: Callable[[tuple], Any],
    seed_of: Callable[[tuple], int],
    params_of: Callable[[tuple], Any],
    variant_of: Callable[[tuple], str],
) -> list[tuple[int, tuple, Any]]:
    """(index, job, rollout) for the (index, job) pairs of one scenario kind, on the batched twin: one twin per
    distinct ``key(job)`` (built from ``scenario_of(job)`` and ``seed_of(job)`` once, reset for each of its jobs),
    the jobs in rounds, round j being the j-th job of every twin, each round one
    :func:`admitgym.sim.batch.run_batch`. Every rollout equals ``run_scenario`` of its job, bit for bit."""
    from admitgym.sim import Twin
    from admitgym.sim.batch import run_batch

    units: dict[Any, list[tuple[int, tuple]]] = {}
    for i, job in chunk:
        units.setdefault(key(job), []).append((i, job))
    members = list(units.values())
    scenarios = [scenario_of(m[0][1]) for m in members]
    twins = [Twin(sc, seed=seed_of(m[0][1])) for sc, m in zip(scenarios, members)]
    out: list[tuple[int, tuple, Any]] = []
    for j in range(max(len(m) for m in members)):
        rows = [u for u, m in enumerate(members) if len(m) > j]
        jobs = [members[u][j] for u in rows]
        n_joints = [len(scenarios[u].config["controller"]["joints"]) for u in rows]
        rollouts = run_batch(
            [scenarios[u] for u in rows],
            [_params_for(params_of(job), n) for (_, job), n in zip(jobs, n_joints)],
            [variant_of(job) for _, job in jobs],
            [seed_of(job) for _, job in jobs],
            twins=[twins[u] for u in rows],
        )
        out += [(i, job, r) for (i, job), r in zip(jobs, rollouts)]
    return out


def _run_chunk(chunk: list[tuple[int, tuple]]) -> list[tuple[int, dict[str, Any]]]:
    """Metrics of (index, job) pairs of one scenario kind (a chunk of :func:`plan_chunks`) in this process, on
    the batched twin (:func:`batch_rounds`: one twin per episode, reset for each of its controllers). The metrics
    equal :func:`run_episode`'s for each job, bit for bit, as run_batch equals run_scenario."""
    from admitgym.envs.scoring import episode_metrics
    from admitgym.sim import load_scenario

    done = batch_rounds(
        chunk,
        key=lambda job: _episode_key(job[0]),
        scenario_of=lambda job: load_scenario(job[0].scenario, job[0].overrides_dict()),
        seed_of=lambda job: job[0].seed,
        params_of=lambda job: job[2],
        variant_of=lambda job: job[3],
    )
    return [(i, episode_metrics(r)) for i, _, r in done]


def _episode_key(ep: Episode) -> tuple[str, str, int]:
    """What fixes an episode's twin and noise: its scenario, overrides and seed (the overrides may hold lists)."""
    return ep.scenario, repr(ep.overrides), ep.seed


def plan_chunks(
    jobs: list[tuple],
    workers: int = 1,
    max_batch: int | None = None,
    key: Callable[[tuple], Any] | None = None,
) -> list[list[tuple[int, tuple]]]:
    """The jobs as chunks of (index, job) pairs for :func:`_run_chunk`: jobs of the same episode (its controllers)
    in the same chunk, chunks of one scenario kind of at most ``max_batch`` (default
    :data:`admitgym.sim.batch.MAX_BATCH`) episodes, consecutive in the plan's order and of near-equal size. With
    several ``workers``, about four chunks per worker or more (smaller chunks if need be), ordered longest first
    (episodes times the scenario's duration), so that a pool that hands them out in turn ends its workers
    together. ``key(job)`` says which jobs share an episode (default: :func:`_episode_key` of ``job[0]``, an
    :class:`Episode`); ``job[0].scenario`` is the scenario kind either way."""
    import math

    from admitgym.sim.batch import MAX_BATCH
    from admitgym.sim.scenario import load_scenario

    max_batch = MAX_BATCH if max_batch is None else int(max_batch)
    if max_batch < 1:
        raise ValueError(f"max_batch must be a positive integer, got {max_batch!r}")
    by_scenario: dict[str, dict[tuple, list[tuple[int, tuple]]]] = {}
    for i, job in enumerate(jobs):
        unit = _episode_key(job[0]) if key is None else key(job)
        by_scenario.setdefault(job[0].scenario, {}).setdefault(unit, []).append((i, job))
    total = sum(len(u) for u in by_scenario.values())
    workers = max(1, int(workers))
    size = max_batch if workers == 1 else max(1, min(max_batch, math.ceil(total / (4 * workers))))
    chunks: list[tuple[float, list[tuple[int, tuple]]]] = []
    for scen, units in by_scenario.items():
        members = list(units.values())
        n = math.ceil(len(members) / size)
        duration = float(load_scenario(scen).config["duration"])
        for c in range(n):
            part = members[c * len(members) // n : (c + 1) * len(members) // n]
            flat = sorted(pair for m in part for pair in m)
            chunks.append((len(part) * duration, flat))
    chunks.sort(key=lambda c: (-c[0], c[1][0][0]))
    return [c for _, c in chunks]


def default_workers() -> int:
    """Worker processes of an evaluation: the machine's cores (at least 1)."""
    import os

    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1))


def run_jobs(
    jobs: list[tuple], workers: int = 1, progress: bool = False, map_fn: Any = None, batch: bool = True
) -> list[dict[str, Any]]:
    """Run (episode, label, params, variant) jobs; their metrics, in the jobs' order.

    ``batch`` (default): in chunks of episodes of one scenario (:func:`plan_chunks`), each chunk one task run by
    the batched twin (:func:`_run_chunk`); else one :func:`run_episode` per job. Both give the same metrics, bit
    for bit. The tasks run through ``map_fn(fn, tasks)`` (e.g. Ray's), or in ``workers`` processes (spawned, so a
    parent that holds torch threads cannot deadlock them), or in this process. ``progress`` counts rollouts.
    """
    if not batch:
        if map_fn is not None:
            return list(map_fn(_run_job, jobs))
        tasks: list[Any] = jobs
        fn: Any = _run_job
    else:
        tasks = plan_chunks(jobs, 1 if map_fn is None and workers <= 1 else max(2, int(workers)))
        fn = _run_chunk
        if map_fn is not None:
            return _place(len(jobs), (pair for res in map_fn(_run_chunk, tasks) for pair in res))
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), desc="evaluate", unit="rollout", leave=False)
    done: list[Any] = []

    def collect(results: Iterable[Any]) -> None:
        for res in results:
            done.append(res)
            if bar is not None:
                bar.update(len(res) if batch else 1)

    from admitgym.workers import WorkerPool

    with WorkerPool(workers) as pool:
        if batch:
            collect(pool.imap(fn, tasks, unordered=True))
        else:
            collect(pool.imap(fn, tasks, chunksize=max(1, min(16, len(tasks) // (8 * workers)))))
    if bar is not None:
        bar.close()
    return _place(len(jobs), (pair for res in done for pair in res)) if batch else done


def _place(n: int, pairs: Iterable[tuple[int, dict[str, Any]]]) -> list[dict[str, Any]]:
    """The (index, metrics) pairs of every job as a list in the jobs' order."""
    out: list[dict[str, Any] | None] = [None] * n
    for i, m in pairs:
        out[i] = m
    missing = [i for i, m in enumerate(out) if m is None]
    if missing:  # pragma: no cover - every chunk returns each of its jobs
        raise RuntimeError(f"no metrics for jobs {missing[:5]}")
    return out  # type: ignore[return-value]


def bootstrap_mean_ci(values: np.ndarray, seed: int = 0, scale: float = 1.0) -> tuple[float, float]:
    """95 % percentile-bootstrap interval of ``scale`` x the mean of ``values`` (one value per context)."""
    from scipy import stats

    x = np.asarray(values, dtype=float)
    if x.size < 2:
        return float("nan"), float("nan")
    if np.all(x == x[0]):
        return float(x[0] * scale), float(x[0] * scale)
    res = stats.bootstrap(
        (x,), np.mean, n_resamples=BOOTSTRAP_RESAMPLES, confidence_level=0.95, method="percentile",
        vectorized=True, rng=np.random.default_rng(seed),
    )  # fmt: skip
    ci = res.confidence_interval
    return float(ci.low * scale), float(ci.high * scale)


def context_groups(episodes: list[Episode]) -> list[list[int]]:
    """The indices of the episodes of each context (its replicates), in the order the contexts first appear."""
    groups: dict[str, list[int]] = {}
    for i, ep in enumerate(episodes):
        groups.setdefault(ep.key(), []).append(i)
    return list(groups.values())


def ratio_interval(per_context: np.ndarray, seed: int = 0) -> dict[str, float]:
    """``{"ratio", "ci_low", "ci_high"}``: the exponential of the mean of per-context log-ratios and of its
    bootstrap interval (:func:`bootstrap_mean_ci`)."""
    lo, hi = bootstrap_mean_ci(per_context, seed)
    return {"ratio": float(np.exp(per_context.mean())), "ci_low": float(np.exp(lo)), "ci_high": float(np.exp(hi))}


def paired_statistics(
    episodes: list[Episode], mine: list[dict[str, Any]], ref: list[dict[str, Any]], seed: int = 0
) -> dict[str, dict[str, float]]:
    """The one aggregation rule (see module) for one controller against Table 1 on the same episodes:
    ``{metric: {"ratio", "ci_low", "ci_high"}}`` for :data:`RATIO_METRICS` and ``{"diff", "ci_low",
    "ci_high"}`` (totals, profile minus Table 1) for :data:`COUNT_METRICS`."""
    from admitgym.envs.scoring import log_ratio, response_floor

    idx = context_groups(episodes)
    out: dict[str, dict[str, float]] = {}
    for k, floor in RATIO_METRICS.items():
        per = []
        for g in idx:
            lr = []
            for i in g:
                f = response_floor(mine[i]["response_kind"]) if floor is None else floor
                lr.append(log_ratio(mine[i][k], ref[i][k], f))
            per.append(np.mean(lr))
        out[k] = ratio_interval(np.asarray(per), seed)
    for k in COUNT_METRICS:
        per_a = np.asarray([sum(mine[i][k] - ref[i][k] for i in g) for g in idx], dtype=float)
        lo, hi = bootstrap_mean_ci(per_a, seed, scale=len(idx))
        out[k] = {"diff": float(per_a.sum()), "ci_low": lo, "ci_high": hi}
    return out


def joint_statistics(
    episodes: list[Episode], mine: list[dict[str, Any]], ref: list[dict[str, Any]], seed: int = 0
) -> dict[str, list[dict[str, float]]]:
    """The one aggregation rule per controlled joint, for scenarios with more than one:
    ``{"vibration"|"vibration_measured"|"lag_error": [{"ratio", "ci_low", "ci_high"} per joint]}`` (the
    geometric mean over contexts of each joint's per-context mean log-ratio to Table 1, bootstrap over
    contexts); empty for a one-joint scenario."""
    from admitgym.envs.scoring import log_ratio

    if not mine or len(mine[0].get("vibration_joints", [])) < 2:
        return {}
    groups = context_groups(episodes)
    out: dict[str, list[dict[str, float]]] = {}
    for key, (name, floor) in JOINT_METRICS.items():
        per = np.asarray(
            [
                np.mean([[log_ratio(a, b, floor) for a, b in zip(mine[i][key], ref[i][key])] for i in g], axis=0)
                for g in groups
            ]
        )  # (contexts, joints)
        out[name] = [ratio_interval(per[:, j], seed) for j in range(per.shape[1])]
    return out


#: the limiter symbols the reference takes from Table 1 (the admittance M, B, K, the limits V, A and T are the
#: profile's own)
LIMITER_SYMBOLS = ("J", "Js", "Jy", "H", "P")


def _dead_zone(episode: Episode) -> list[float]:
    """The dead zone F (Nm) of the controlled joints in an episode's scenario: what |f| is measured after."""
    from admitgym.sim.scenario import load_scenario

    cfg = load_scenario(episode.scenario, episode.overrides_dict()).config
    return [float(cfg["sensor"]["dead_zone"][j]) for j in cfg["controller"]["joints"]]


def reference_params(params: LimiterParams | Schedule) -> LimiterParams:
    """The reference of a profile: Table 1's limiter (J, Js, Jy, H, P) on the profile's own admittance and
    limits (M, B, K, V, A, T), per joint when the profile is; a ConfigError naming the field if Table 1's limiter
    is not valid there (eq. (32): P >= A/J - T with the profile's A). A schedule's sets share M, B, K, V, A, P,
    T (:data:`admitgym.control.schedule.SHARED`), so its reference is that of its set 0."""
    from admitgym.errors import ConfigError

    if isinstance(params, Schedule):
        params = params.sets[0]

    table1 = LimiterParams.paper().to_dict()
    own = params.to_dict()
    try:
        return LimiterParams.from_mapping({**own, **{s: table1[s] for s in LIMITER_SYMBOLS}})
    except ValueError as e:
        raise ConfigError(f"Table 1's limiter is not valid with this profile's A = {own['A']}: {e}") from None


def evaluate(
    params: LimiterParams | Schedule,
    plan: list[Episode],
    variant: str = "cP",
    progress: bool = True,
    map_fn: Any = None,
    workers: int | None = None,
    seed: int = 0,
    controllers: Iterable[str] = CONTROLLERS,
    leave_out_unstable: bool = True,
) -> dict[str, dict[str, dict[str, Any]]]:
    """``{scenario: {"profile"|"paper"|"cN": {metric: value, ..., "intervals": {...}}}}`` over the plan.

    Absolute metrics are means over the episodes; contact_losses and violations totals. Each row also carries
    the evidence: ``episodes``, ``contexts``, ``replicates`` (the fewest episodes of any context) and
    ``contexts_set`` (the context set the plan was drawn from, e.g. ``heldout``), ``full_grid`` (the plan ran
    that set's whole grid); the ``paper`` and ``cN`` rows their ``params`` (:func:`reference_params`: Table 1's
    limiter on the profile's admittance and limits). ``ratio_vibration``
    and ``ratio_responsiveness`` (of the ``response`` figure) and ``intervals`` (:func:`paired_statistics`)
    compare with Table 1 by the module's one aggregation rule. ``map_fn`` (e.g. Ray's: one task per chunk) or
    ``workers`` processes (default: every core) run the rollouts (:func:`run_jobs`); ``seed`` seeds the
    bootstrap. ``controllers`` must include ``paper``.

    ``leave_out_unstable``: an episode on which the twin is physically unstable is left out of every row and
    ratio, and counted in the rows' ``left_out`` (episodes, contexts gone whole, twins, the rule, how many of
    them each controller spent at the cap, and ``capped_kept``: the kept episodes on which a controller itself
    did): unstable means a reference (Table 1, or cN when evaluated) had a joint at its torque cap on more than
    :data:`MAX_SATURATED_FRACTION` of the ticks (the ensemble's saturation threshold, applied per episode and
    to the references; the ensemble drops a whole twin if any run of any controller crosses it, and also
    checks MuJoCo divergence, which the evaluation does not see). There the reference is not a working arm,
    so no ratio to it means anything: a profile gains nothing from Table 1's failure and loses nothing by its
    own there (both are reported); a profile that makes a stable twin saturate keeps that episode counted
    against it (violations). The references run on the profile's own admittance (:func:`reference_params`),
    so profiles with other M, B, K may be judged on other episodes.
    """
    controllers = tuple(controllers)
    if "paper" not in controllers or not set(controllers) <= set(CONTROLLERS):
        raise ValueError(f"controllers must include 'paper' and be among {CONTROLLERS}, got {controllers}")
    paper = reference_params(params)
    spec = {"profile": (params, variant), "paper": (paper, "cP"), "cN": (paper, "cN")}
    jobs = [(ep, who, *spec[who]) for ep in plan for who in controllers]
    results = run_jobs(jobs, default_workers() if workers is None else int(workers), progress, map_fn)
    per: dict[str, dict[str, list[dict[str, Any]]]] = {}
    eps: dict[str, list[Episode]] = {}
    for (ep, who, _, _), m in zip(jobs, results):
        per.setdefault(ep.scenario, {}).setdefault(who, []).append(m)
        if who == "paper":
            eps.setdefault(ep.scenario, []).append(ep)
    left_out: dict[str, dict[str, Any]] = {}
    if leave_out_unstable:
        for scen in per:
            per[scen], eps[scen], left_out[scen] = _leave_out_unstable(per[scen], eps[scen])
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for scen, by in per.items():
        out[scen] = {}
        dead_zone = _dead_zone(eps[scen][0])
        for who, ms in by.items():
            row: dict[str, Any] = {}
            for k in METRICS:
                vals = [m[k] for m in ms]
                row[k] = int(np.sum(vals)) if k in COUNT_METRICS else float(np.mean(vals))
            row["response_kind"] = ms[0]["response_kind"]
            if len(ms[0].get("vibration_joints", [])) > 1:  # per controlled joint: means over the episodes
                for key, (name, _) in JOINT_METRICS.items():
                    row[f"{name}_joints"] = [float(x) for x in np.mean([m[key] for m in ms], axis=0)]
            row["episodes"] = len(ms)
            per_ctx = Counter(e.key() for e in eps[scen])
            row["contexts"] = len(per_ctx)
            row["replicates"] = min(per_ctx.values())
            sets = sorted({e.context_set for e in eps[scen]})
            row["contexts_set"] = sets[0] if len(sets) == 1 else "+".join(sets)
            row["full_grid"] = len(sets) == 1 and all(e.full_grid for e in eps[scen])
            if who != "profile":
                row["params"] = paper.to_dict()
            else:
                row["scheduled"] = isinstance(params, Schedule)
            row["dead_zone"] = dead_zone
            if scen in left_out:
                row["left_out"] = left_out[scen]
            out[scen][who] = row
        for who in by:
            if who == "paper":
                continue
            iv = paired_statistics(eps[scen], by[who], by["paper"], seed)
            out[scen][who]["intervals"] = iv
            joints = joint_statistics(eps[scen], by[who], by["paper"], seed)
            if joints:
                out[scen][who]["intervals_joints"] = joints
            out[scen][who]["ratio_vibration"] = iv["vibration"]["ratio"]
            out[scen][who]["ratio_responsiveness"] = iv["response"]["ratio"]
    return out


def left_out_line(lo: Mapping[str, Any]) -> str:
    """One line on the episodes left out of a scenario (:func:`evaluate`'s ``left_out``)."""
    capped = ", ".join(f"{w} {n}" for w, n in lo.get("capped", {}).items())
    return (
        f"  left out: {lo['episodes']} episodes ({lo['contexts']} contexts whole) on physically unstable twins "
        f"{lo['twins']} ({lo['rule']}; at the cap there: {capped})"
    )


def _leave_out_unstable(
    by: dict[str, list[dict[str, Any]]], episodes: list[Episode]
) -> tuple[dict[str, list[dict[str, Any]]], list[Episode], dict[str, Any]]:
    """The rows and episodes of one scenario without those on a physically unstable twin (see :func:`evaluate`),
    and the record of what was left out."""
    refs = [who for who in ("paper", "cN") if who in by]

    def capped(m: Mapping[str, Any]) -> bool:  # NaN counts as capped; metrics from before the field as not
        x = float(m.get("saturated_fraction", 0.0))
        return not x <= MAX_SATURATED_FRACTION

    bad = [any(capped(by[w][i]) for w in refs) for i in range(len(episodes))]
    if all(bad):
        raise ValueError(
            f"every {episodes[0].scenario} episode is on a physically unstable twin (the references at the torque "
            f"cap on more than {MAX_SATURATED_FRACTION:.0%} of the ticks): nothing left to compare"
        )
    keep = [i for i, b in enumerate(bad) if not b]
    kept_groups = {episodes[i].key() for i in keep}
    gone = {episodes[i].key() for i, b in enumerate(bad) if b} - kept_groups
    record = {
        "episodes": int(sum(bad)),
        "contexts": len(gone),
        "twins": sorted({int(episodes[i].twin) for i, b in enumerate(bad) if b and episodes[i].twin is not None}),
        "rule": f"{' or '.join(refs)} at the torque cap on more than {MAX_SATURATED_FRACTION:.0%} of the ticks",
        # what the other controllers did there (not counted for or against them)
        "capped": {w: int(sum(capped(ms[i]) for i, b in enumerate(bad) if b)) for w, ms in by.items()},
        # episodes kept (the references within the rule) on which a controller itself sat at the cap
        "capped_kept": {w: int(sum(capped(ms[i]) for i in keep)) for w, ms in by.items()},
    }
    return {w: [ms[i] for i in keep] for w, ms in by.items()}, [episodes[i] for i in keep], record


def _ci(iv: Mapping[str, float] | None, key: str = "ratio") -> str:
    if not iv:
        return f"{1.0:6.3f} {'':>16s}"
    return f"{iv[key]:6.3f} [{iv['ci_low']:6.3f}, {iv['ci_high']:6.3f}]"


def _diff(iv: Mapping[str, float] | None) -> str:
    if not iv:
        return f"{'-':>18s}"
    return f"{iv['diff']:+5.0f} [{iv['ci_low']:+4.0f}, {iv['ci_high']:+4.0f}]"


def format_table(results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> str:
    """The evaluation as a plain-text table, one block per scenario, with the intervals against Table 1."""
    lines = []
    for scen, rows in results.items():
        ref = rows["paper"]
        n, nc = ref["episodes"], ref.get("contexts", ref["episodes"])
        kind = ref.get("response_kind", "response")
        unit = "s" if kind in ("settling_s", "force_iae_s") else "rad/s"
        lines.append(
            f"{scen}: {nc} context{'s' if nc > 1 else ''}, {n} episode{'s' if n > 1 else ''}; x Table 1 = geometric "
            "mean of per-context ratios [95 % bootstrap CI over contexts]; losses/violations: totals (vs Table 1)"
        )
        lo = ref.get("left_out") or {}
        if lo.get("episodes"):
            lines.append(left_out_line(lo))
        lines.append(
            f"{'':8s} {'vib. Nm':>8s} {'x Table 1 [95 % CI]':>27s} {'meas. Nm':>8s} {'floor':>6s} "
            f"{kind + ' ' + unit:>16s} {'x Table 1 [95 % CI]':>27s} {'impact':>6s} {'losses':>6s} {'(vs T1)':>18s} "
            f"{'viol.':>6s} {'(vs T1)':>18s}"
        )
        for who in CONTROLLERS:
            if who not in rows:
                continue
            r = rows[who]
            iv = r.get("intervals", {})
            lines.append(
                f"{who:8s} {r['vibration']:8.4g} {_ci(iv.get('vibration')):>27s} {r['vibration_measured']:8.4g} "
                f"{r['noise_floor']:6.3g} {r['response']:16.4g} {_ci(iv.get('response')):>27s} "
                f"{r['impact_ratio']:6.3g} {r['contact_losses']:6d} {_diff(iv.get('contact_losses')):>18s} "
                f"{r['violations']:6d} {_diff(iv.get('violations')):>18s}"
            )
        lines += _joint_lines(rows)
        lines.append("")
    return "\n".join(lines)


def _joint_lines(rows: Mapping[str, Mapping[str, Any]]) -> list[str]:
    """Per-joint lines of a scenario with several controlled joints: each controller's ratio to Table 1 with its
    interval, per joint, for the true and measured vibration and the lag error."""
    if not any("intervals_joints" in r for r in rows.values()):
        return []
    names = {"vibration": "vib. (true)", "vibration_measured": "vib. (meas.)", "lag_error": "lag error"}
    n = len(rows["paper"]["vibration_joints"])
    out = ["  per joint, x Table 1 [95 % CI] (Table 1's own value below each block):"]
    for name, title in names.items():
        out.append(f"  {title:12s} " + " ".join(f"{'joint ' + str(j):>24s}" for j in range(n)))
        for who in CONTROLLERS:
            if who in rows and "intervals_joints" in rows[who]:
                out.append(f"  {who:12s} " + " ".join(f"{_ci(x):>24s}" for x in rows[who]["intervals_joints"][name]))
        unit = "rad/s" if name == "lag_error" else "Nm"
        out.append(f"  {'T1 ' + unit:12s} " + " ".join(f"{x:>24.4g}" for x in rows["paper"][f"{name}_joints"]))
    return out


def params_summary(params: LimiterParams | Schedule) -> str:
    """J, Js, Jy, H in one line (a schedule: each set's, and its switching rule)."""
    if isinstance(params, Schedule):
        sets = "; ".join(f"set {i}: {params_summary(p)}" for i, p in enumerate(params.sets))
        rule = f"threshold_on={list(params.threshold_on)}, threshold_off={list(params.threshold_off)} Nm"
        return f"{sets}; {rule}, dwell={params.dwell}"
    d = params.to_dict()
    return ", ".join(f"{s}={d[s]}" for s in SYMBOLS if s in ("J", "Js", "Jy", "H"))
