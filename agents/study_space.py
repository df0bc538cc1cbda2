"""What an Optuna study searches, and what it minimises: one parameter set, or a two-mode schedule.

``optuna.schedule: none`` (:class:`OneSet`): the tuners' one space (:mod:`admitgym.envs.space`, four unit
numbers); objectives the pooled vibration and response ratios to Table 1 over the study's contexts; constraints
no extra contact loss, no extra torque-cap tick, eq. (32).

``optuna.schedule: two_mode`` (:class:`TwoMode`): a :class:`~admitgym.control.schedule.Schedule` of two sets,
set 0 ``low_force`` and set 1 ``high_force``, each from the same four-number space, and its switching rule:

======================  ======================================================================================
unit                    map
======================  ======================================================================================
low_*, high_*           the four numbers of :mod:`admitgym.envs.space` for each set
on_unit                 threshold_on, log-uniform on [0.05, 3] Nm (|f| after the dead zone)
off_unit                threshold_off / threshold_on, uniform on [0.1, 0.9] (hysteresis)
dwell_unit              dwell, round(250 u) steps of T (0-0.5 s at 2 ms)
======================  ======================================================================================

The sets must share P (the region (8), :data:`admitgym.control.schedule.SHARED`); each set's own P is the
space's (Table 1's, raised where J is below its floor), and the schedule takes the larger for both, which keeps
eq. (32) for both (P >= A/J - T and H >= 1/P only get easier as P grows).

Its objectives are the two figures the schedule exists for, each a ratio to Table 1 on the same episodes: the
contact vibration and the hand-guiding lag. The other figures of the verdict (:mod:`admitgym.evaluation.verdict`)
are constraints on the study's training contexts: contact response (force IAE) and contact impact at most
``optuna.response_bound`` (default 1.10, the verdict's margin), hand vibration at most 1, plus those of
:class:`OneSet`. A study drives its front onto its constraints' boundaries, where the estimates on a few training
contexts are most often optimistic (the winner's curse), so a bound below the verdict's margin leaves room for the
held-out shift. The study needs contact and hand contexts both (``env.scenarios``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from admitgym.control.params import LimiterParams
from admitgym.control.schedule import Schedule
from admitgym.envs.space import UNIT_KEYS, params_from_unit, unit_from_params
from admitgym.errors import ConfigError
from admitgym.evaluation.verdict import NONINFERIORITY_MARGIN
from agents.train_config import SCHEDULES

SET_COLUMNS = ("J", "Js", "Jy", "H")
ON_RANGE = (0.05, 3.0)  # Nm, threshold_on
OFF_FRACTION = (0.1, 0.9)  # threshold_off / threshold_on
DWELL_MAX = 250  # steps
MODES = ("low", "high")  # the sets' prefixes: set 0 below the levels, set 1 above
MARGIN = 1.0 + NONINFERIORITY_MARGIN  # the verdict's non-inferiority bound on a response ratio, 1.10


def _eq32(p: LimiterParams) -> float:
    """Eq. (32)'s margin A/J - T - P (s): feasible when <= 0."""
    return float(p.A) / float(p.J) - float(p.T) - float(p.P)


class OneSet:
    """One parameter set (the tuners' one space)."""

    name = "none"
    columns: tuple[str, ...] = ("J", "Js", "Jy", "H", "P")
    constraint_names: tuple[str, ...] = ("extra_contact_losses", "extra_violations", "eq32_margin")
    objective_names: tuple[str, ...] = ("vibration_ratio", "response_ratio")
    #: front.csv's columns of the objectives (the front plot's axes) and their axis labels
    plot_axes: tuple[str, str] = ("vibration", "response")
    plot_labels: tuple[str, str] = ("vibration / Table 1", "response (contact force IAE; hand lag error) / Table 1")

    def __init__(self, base: LimiterParams) -> None:
        self.base = base

    def table1_point(self) -> dict[str, float]:
        return unit_from_params(self.base)

    def suggest(self, trial: Any) -> LimiterParams:
        return params_from_unit({k: trial.suggest_float(k, 0.0, 1.0) for k in UNIT_KEYS}, self.base)

    def record(self, p: LimiterParams) -> dict[str, float]:
        return {k: float(getattr(p, k)) for k in self.columns}

    def from_record(self, r: Mapping[str, Any]) -> LimiterParams:
        return self.base.replace(**{k: float(r[k]) for k in self.columns})

    def history_set(self, p: LimiterParams) -> LimiterParams:
        """The set whose J, Js, Jy, H go into history.csv."""
        return p

    def objectives(self, sc: Mapping[str, Any]) -> list[float]:
        return [sc["vibration"], sc["response"]]

    def constraints(self, sc: Mapping[str, Any], p: LimiterParams) -> list[float]:
        return [float(sc["extra_contact_losses"]), float(sc["extra_violations"]), _eq32(p)]


class TwoMode(OneSet):
    """A two-set schedule: ``low_force`` (set 0) below the levels, ``high_force`` (set 1) above them.

    The sets are named by the rule, not by a use: what each one ends up doing is the study's finding (in the
    studies of docs/two-mode.md the hand pushed harder than the contact, so set 1 served the hand)."""

    name = "two_mode"
    columns = (
        *(f"low_{k}" for k in SET_COLUMNS), *(f"high_{k}" for k in SET_COLUMNS), "P",
        "threshold_on", "threshold_off", "dwell",
    )  # fmt: skip
    constraint_names = (
        *OneSet.constraint_names, "contact_response_over_margin", "contact_impact_over_margin",
        "hand_vibration_over_1",
    )  # fmt: skip
    objective_names = ("contact_vibration_ratio", "hand_lag_ratio")
    plot_axes = ("contact_vibration", "hand_lag")
    plot_labels = ("contact vibration / Table 1", "hand-guiding lag error / Table 1")
    set_names = ("low_force", "high_force")

    def __init__(self, base: LimiterParams, bound: float = MARGIN) -> None:
        super().__init__(base)
        self.bound = float(bound)  # the constraints' bound on the contact response and impact ratios

    def table1_point(self) -> dict[str, float]:
        u = unit_from_params(self.base)
        # both sets Table 1: the schedule is Table 1 whatever its levels (these are mid-range)
        return {**{f"low_{k}": v for k, v in u.items()}, **{f"high_{k}": v for k, v in u.items()},
                "on_unit": 0.5, "off_unit": 0.5, "dwell_unit": 0.2}  # fmt: skip

    def schedule(self, u: Mapping[str, float]) -> Schedule:
        """The schedule of a unit point (a mapping of this space's unit keys); always valid."""
        sets = [params_from_unit({k: u[f"{m}_{k}"] for k in UNIT_KEYS}, self.base) for m in MODES]
        P = max(float(s.P) for s in sets)
        sets = [s.replace(P=P) for s in sets]
        lo, hi = ON_RANGE
        on = lo * math.exp(float(u["on_unit"]) * math.log(hi / lo))
        off = on * (OFF_FRACTION[0] + float(u["off_unit"]) * (OFF_FRACTION[1] - OFF_FRACTION[0]))
        return Schedule(tuple(sets), on, off, round(DWELL_MAX * float(u["dwell_unit"])))

    def suggest(self, trial: Any) -> Schedule:  # type: ignore[override]
        keys = [f"{m}_{k}" for m in MODES for k in UNIT_KEYS] + ["on_unit", "off_unit", "dwell_unit"]
        return self.schedule({k: trial.suggest_float(k, 0.0, 1.0) for k in keys})

    def record(self, s: Schedule) -> dict[str, float]:  # type: ignore[override]
        r = {f"{m}_{k}": float(getattr(p, k)) for m, p in zip(MODES, s.sets) for k in SET_COLUMNS}
        return {**r, "P": float(s.sets[0].P), "threshold_on": float(s.threshold_on[0]),
                "threshold_off": float(s.threshold_off[0]), "dwell": float(s.dwell)}  # fmt: skip

    def from_record(self, r: Mapping[str, Any]) -> Schedule:  # type: ignore[override]
        sets = tuple(
            self.base.replace(P=float(r["P"]), **{k: float(r[f"{m}_{k}"]) for k in SET_COLUMNS}) for m in MODES
        )
        return Schedule(sets, float(r["threshold_on"]), float(r["threshold_off"]), round(float(r["dwell"])))

    def history_set(self, s: Schedule) -> LimiterParams:  # type: ignore[override]
        return s.sets[1]

    def objectives(self, sc: Mapping[str, Any]) -> list[float]:
        return [sc["contact_vibration"], sc["hand_lag"]]

    def constraints(self, sc: Mapping[str, Any], s: Schedule) -> list[float]:  # type: ignore[override]
        base = [float(sc["extra_contact_losses"]), float(sc["extra_violations"]), max(_eq32(p) for p in s.sets)]
        b = self.bound
        return [*base, math.log(sc["contact_response"] / b), math.log(sc["contact_impact"] / b),
                math.log(sc["hand_vibration"])]  # fmt: skip


def study_space(cfg: Mapping[str, Any], base: LimiterParams) -> OneSet:
    """The space of ``cfg["optuna"]["schedule"]``; two_mode needs contact and hand in ``env.scenarios``."""
    name = (cfg.get("optuna") or {}).get("schedule", "none") or "none"
    if name not in SCHEDULES:
        raise ConfigError(f"config: optuna.schedule must be one of {list(SCHEDULES)}, got {name!r}")
    if name == "none":
        return OneSet(base)
    from agents.env_factory import context_sampler

    scen = set(context_sampler(cfg).scenarios)
    if not {"contact", "hand"} <= scen:
        raise ConfigError(
            f"config: optuna.schedule two_mode needs env.scenarios with contact and hand, got {sorted(scen)}"
        )
    bound = (cfg.get("optuna") or {}).get("response_bound", MARGIN)
    if not (isinstance(bound, (int, float)) and not isinstance(bound, bool) and 0.5 <= bound <= 2.0):
        raise ConfigError(f"config: optuna.response_bound must be a number in [0.5, 2], got {bound!r}")
    return TwoMode(base, float(bound))
