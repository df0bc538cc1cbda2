"""Scoring a limiter parameter set on a context: one twin rollout, its metrics, and the reward terms.

Vibration is measured on the twin's true motor torque (see :func:`episode_metrics`). The reward of the tuning
environment is

    r = -(w_v vibration / vibration_paper + w_r responsiveness / responsiveness_paper)
        - w_c contact_losses - w_x min(1, violations / 50)

where the ``_paper`` values are those of the Table 1 profile (cP) on the same context and the same noise
seed (floored at 1e-3 Nm and 1e-4 rad/s so that a near-zero reference cannot blow up the ratio). So Table 1
scores -(w_v + w_r) on every context, and a profile that halves the vibration at equal responsiveness
scores -(w_v / 2 + w_r).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np

from admitgym.control.params import LimiterParams
from admitgym.envs.context import Context

VIBRATION_FLOOR_NM = 1e-3
RESPONSIVENESS_FLOOR = 1e-4
VIOLATION_SCALE = 50


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (dimensionless)."""

    vibration: float = 1.0
    responsiveness: float = 1.0
    contact_loss: float = 1.0
    violation: float = 1.0

    def __post_init__(self) -> None:
        for k, v in self.__dict__.items():
            if not (isinstance(v, (int, float)) and v >= 0):
                raise ValueError(f"reward weight {k} must be a number >= 0, got {v!r}")


def episode_metrics(rollout: Any) -> dict[str, Any]:
    """The metrics of one rollout used for tuning and evaluation.

    ``evaluate_rollout``'s figures (see :mod:`admitgym.sim.metrics`), except that ``vibration`` is the 15 Hz
    high-pass std of the twin's true motor torque (Nm) over the statistics window, averaged over the
    controlled joints: the physical vibration, without the sensor's current noise, which in stiff contact
    is a floor of the same size as cP's vibration and would hide the differences between profiles. The
    figure from the measured torque estimate k_t c (what a real robot reports) is kept as
    ``vibration_measured``.
    """
    import numpy as np

    from admitgym.sim.metrics import evaluate_rollout, highpass_std

    out = dict(evaluate_rollout(rollout))
    cutoff = rollout.settings.get("metrics.highpass_hz", 15.0)
    true = highpass_std(rollout.motor_torque[:, rollout.joints], rollout.t, rollout.window, cutoff)
    out["vibration_measured"] = out["vibration"]
    out["vibration"] = float(np.mean(true))
    return out


def rollout_metrics(
    context: Context,
    params: LimiterParams,
    variant: str = "cP",
    episode_overrides: dict[str, Any] | None = None,
    seed: int | None = None,
    keep_rollout: bool = False,
) -> dict[str, Any]:
    """Run the context's scenario in the twin with ``params``; return the metrics of ``evaluate_rollout``.

    ``seed`` defaults to the context's own seed (sensor noise). With ``keep_rollout`` the rollout is returned
    under the key ``"rollout"``.
    """
    from admitgym.sim.rollout import run_scenario
    from admitgym.sim.scenario import load_scenario

    overrides = {**(episode_overrides or {}), **context.overrides()}
    scenario = load_scenario(context.scenario, overrides)
    rollout = run_scenario(scenario, params, variant=variant, seed=context.seed() if seed is None else seed)
    out = episode_metrics(rollout)
    out["ticks"] = len(rollout.t)
    if not all(np.isfinite(out[k]) for k in ("vibration", "responsiveness")):
        from admitgym.errors import ConfigError

        raise ConfigError(
            f"the {context.scenario} rollout has no data in its statistics window {rollout.window} s "
            f"(duration {rollout.t[-1]:.3g} s): lengthen the episode (episode_overrides.{context.scenario}.duration)"
        )
    if keep_rollout:
        out["rollout"] = rollout
    return out


def _hashable(overrides: dict[str, Any]) -> tuple:
    """A cache key of scenario overrides (per-joint lists as tuples)."""
    return tuple(sorted((k, tuple(v) if isinstance(v, list) else v) for k, v in overrides.items()))


class ReferenceCache:
    """Metrics of the Table 1 profile (cP) per context, computed once (LRU of ``maxsize`` contexts)."""

    def __init__(self, reference: LimiterParams | None = None, maxsize: int = 4096) -> None:
        self.reference = reference or LimiterParams.paper()
        self.maxsize = maxsize
        self._cache: OrderedDict[tuple, dict[str, Any]] = OrderedDict()
        self.misses = 0

    def get(self, context: Context, episode_overrides: dict[str, Any] | None = None) -> dict[str, Any]:
        key = (context.key(), _hashable(episode_overrides or {}))
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        self.misses += 1
        m = rollout_metrics(context, self.reference, "cP", episode_overrides)
        self._cache[key] = m
        if len(self._cache) > self.maxsize:
            self._cache.popitem(last=False)
        return m


def reward_terms(metrics: dict[str, Any], reference: dict[str, Any], weights: RewardWeights) -> dict[str, float]:
    """The reward and each of its terms (all already weighted and signed as they enter the reward)."""
    vib = metrics["vibration"] / max(reference["vibration"], VIBRATION_FLOOR_NM)
    resp = metrics["responsiveness"] / max(reference["responsiveness"], RESPONSIVENESS_FLOOR)
    terms = {
        "reward_vibration": -weights.vibration * vib,
        "reward_responsiveness": -weights.responsiveness * resp,
        "reward_contact_loss": -weights.contact_loss * float(metrics["contact_losses"]),
        "reward_violation": -weights.violation * min(1.0, metrics["violations"] / VIOLATION_SCALE),
    }
    terms["reward"] = sum(terms.values())
    terms["vibration_ratio"] = vib
    terms["responsiveness_ratio"] = resp
    return terms
