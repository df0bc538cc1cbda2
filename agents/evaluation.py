"""Evaluating a profile against the paper's Table 1 and cN on the same contexts and seeds.

Each episode is one full scenario rollout in the twin. The three controllers of a comparison run on the same
context and the same sensor-noise seed, so their differences are the controllers' alone:

- ``profile``: cP with the profile's limiter parameters (joint 0's set is used for every joint of a
  six-joint scenario when the profile controls one joint);
- ``paper``: cP with Table 1;
- ``cN``: Table 1 with the simple jerk limiter J = [-J, J].

Vibration is the 15 Hz high-pass std of the true motor torque (``vibration``) and of the measured torque
estimate k_t c (``vibration_measured``); see :func:`admitgym.envs.scoring.episode_metrics`.

The dead zone F and the speedJ acceleration A* are the scenario's (the profile's own F is for deployment).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from admitgym.control.params import SYMBOLS, LimiterParams
from admitgym.envs.context import Context, context_set, load_env_config

SCENARIOS = ("contact", "hand", "circle")
CONTROLLERS = ("profile", "paper", "cN")
METRICS = ("vibration", "vibration_measured", "responsiveness", "contact_losses", "violations")


@dataclass(frozen=True)
class Episode:
    """One evaluation episode: a scenario, its overrides (dotted keys) and the noise seed."""

    scenario: str
    overrides: tuple[tuple[str, Any], ...]
    seed: int

    def overrides_dict(self) -> dict[str, Any]:
        return dict(self.overrides)


def plan_episodes(
    scenarios: Iterable[str],
    episodes: int = 1,
    contexts: str = "default",
    seed: int = 0,
    overrides: Mapping[str, Any] | None = None,
    env_config: str | None = None,
) -> list[Episode]:
    """The episodes of an evaluation.

    ``contexts="default"``: the scenario's own settings (plus ``overrides``), noise seeds seed .. seed+N-1.
    ``"heldout"`` or ``"train"``: N contexts per scenario drawn from that set of the environment config with
    ``numpy.random.default_rng(seed)`` (``overrides`` still applied on top).
    """
    if int(episodes) != episodes or episodes < 1:
        raise ValueError(f"episodes must be a positive integer, got {episodes!r}")
    overrides = dict(overrides or {})
    plan: list[Episode] = []
    for s in scenarios:
        if s not in SCENARIOS:
            raise ValueError(f"scenario must be one of {[*SCENARIOS, 'all']}, got {s!r}")
        if contexts == "default":
            for i in range(episodes):
                plan.append(Episode(s, tuple(sorted(overrides.items())), seed + i))
            continue
        cfg = load_env_config(env_config)
        cs = context_set({**cfg, "scenarios": [s]}, contexts)
        rng = np.random.default_rng(seed)
        for _ in range(episodes):
            ctx: Context = cs.sample(rng)
            ov = {**ctx.overrides(), **overrides}
            plan.append(Episode(s, tuple(sorted(ov.items())), ctx.seed()))
    return plan


def _params_for(params: LimiterParams, n_joints: int) -> LimiterParams:
    """The parameters for a scenario with ``n_joints`` controlled joints."""
    n = params.n_joints
    if n in (None, n_joints):
        return params
    if n == 1:
        return params.joint(0)
    raise ValueError(f"the profile has {n} joints but the scenario controls {n_joints}")


def run_episode(episode: Episode, params: LimiterParams, variant: str) -> dict[str, Any]:
    """Metrics of one episode (see ``admitgym.sim.metrics.evaluate_rollout``)."""
    from admitgym.envs.scoring import episode_metrics
    from admitgym.sim.rollout import run_scenario
    from admitgym.sim.scenario import load_scenario

    scenario = load_scenario(episode.scenario, episode.overrides_dict())
    n = len(scenario.config["controller"]["joints"])
    rollout = run_scenario(scenario, _params_for(params, n), variant=variant, seed=episode.seed)
    return episode_metrics(rollout)


def evaluate(
    params: LimiterParams,
    plan: list[Episode],
    variant: str = "cP",
    progress: bool = True,
    map_fn: Any = None,
) -> dict[str, dict[str, dict[str, Any]]]:
    """``{scenario: {"profile"|"paper"|"cN": {metric: value}}}`` averaged over the plan's episodes.

    vibration and responsiveness are means; contact_losses and violations are totals. ``ratio_*`` entries
    give profile / paper and cN / paper. ``map_fn`` (default: the built-in ``map``) runs the jobs, so a
    caller can fan them out.
    """
    paper = LimiterParams.paper()
    jobs = []
    for ep in plan:
        jobs += [(ep, "profile", params, variant), (ep, "paper", paper, "cP"), (ep, "cN", paper, "cN")]
    run = map_fn or map
    if progress and map_fn is None:
        from tqdm import tqdm

        results = [run_episode(ep, p, v) for ep, _, p, v in tqdm(jobs, desc="evaluate", unit="rollout", leave=False)]
    else:
        results = list(run(lambda job: run_episode(job[0], job[2], job[3]), jobs))
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for (ep, who, _, _), m in zip(jobs, results):
        acc = out.setdefault(ep.scenario, {}).setdefault(who, {k: [] for k in METRICS})
        for k in METRICS:
            acc[k].append(m[k])
    for scen in out.values():
        for who, acc in scen.items():
            scen[who] = {
                "vibration": float(np.mean(acc["vibration"])),
                "vibration_measured": float(np.mean(acc["vibration_measured"])),
                "responsiveness": float(np.mean(acc["responsiveness"])),
                "contact_losses": int(np.sum(acc["contact_losses"])),
                "violations": int(np.sum(acc["violations"])),
                "episodes": len(acc["vibration"]),
            }
        ref = scen["paper"]
        for who in ("profile", "cN"):
            for k in ("vibration", "responsiveness"):
                scen[who][f"ratio_{k}"] = scen[who][k] / ref[k] if ref[k] > 0 else float("nan")
    return out


def format_table(results: Mapping[str, Mapping[str, Mapping[str, Any]]]) -> str:
    """The evaluation as a plain-text table, one block per scenario."""
    lines = []
    head = (
        f"{'':10s} {'vibration Nm':>13s} {'x paper':>8s} {'resp. rad/s':>12s} {'x paper':>8s} "
        f"{'losses':>7s} {'viol.':>6s}"
    )
    for scen, rows in results.items():
        n = rows["paper"]["episodes"]
        lines.append(f"{scen} ({n} episode{'s' if n > 1 else ''})")
        lines.append(head)
        for who in CONTROLLERS:
            r = rows[who]
            rv = r.get("ratio_vibration", 1.0)
            rr = r.get("ratio_responsiveness", 1.0)
            lines.append(
                f"{who:10s} {r['vibration']:13.4g} {rv:8.3f} {r['responsiveness']:12.4g} {rr:8.3f} "
                f"{r['contact_losses']:7d} {r['violations']:6d}"
            )
        lines.append("")
    return "\n".join(lines)


def params_summary(params: LimiterParams) -> str:
    """J, Js, Jy, H in one line."""
    d = params.to_dict()
    return ", ".join(f"{s}={d[s]}" for s in SYMBOLS if s in ("J", "Js", "Jy", "H"))
