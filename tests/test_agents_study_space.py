"""The studies' spaces: every two-mode point is a valid schedule, Table 1 is in it, and the record round-trips."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from admitgym.control.params import LimiterParams
from admitgym.control.schedule import Schedule
from admitgym.errors import ConfigError
from agents.study_space import DWELL_MAX, MARGIN, ON_RANGE, OneSet, TwoMode, study_space

KEYS = [f"{m}_{k}" for m in ("low", "high") for k in ("J_unit", "Jy_unit", "h_unit", "knee_unit")]
UNIT = st.floats(0.0, 1.0, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(UNIT, min_size=11, max_size=11))
def test_every_two_mode_point_is_a_valid_schedule_that_round_trips(u):
    space = TwoMode(LimiterParams.paper())
    point = dict(zip([*KEYS, "on_unit", "off_unit", "dwell_unit"], u))
    s = space.schedule(point)  # Schedule validates eq. (32) for each set and the shared symbols
    assert isinstance(s, Schedule) and len(s.sets) == 2
    assert s.sets[0].P == s.sets[1].P  # shared
    own = [space.schedule({**point}).sets[i].P for i in (0, 1)]
    assert s.sets[0].P == max(own)
    on, off = float(s.threshold_on[0]), float(s.threshold_off[0])
    assert ON_RANGE[0] * (1 - 1e-12) <= on <= ON_RANGE[1] * (1 + 1e-12)
    assert 0.1 * on * (1 - 1e-12) <= off <= 0.9 * on * (1 + 1e-12)
    assert 0 <= s.dwell <= DWELL_MAX
    back = space.from_record(space.record(s))
    assert back.to_dict() == s.to_dict()


def test_the_table1_point_is_table1_in_both_sets():
    space = TwoMode(LimiterParams.paper())
    s = space.schedule(space.table1_point())
    t1 = LimiterParams.paper()
    for p in s.sets:
        for k in ("J", "Js", "Jy", "H", "P"):
            assert float(getattr(p, k)) == pytest.approx(float(getattr(t1, k)), rel=1e-9)


def test_two_mode_objectives_and_constraints_at_the_verdicts_margins():
    space = TwoMode(LimiterParams.paper())
    s = space.schedule(space.table1_point())
    sc = {"contact_vibration": 0.6, "hand_lag": 1.05, "extra_contact_losses": 0, "extra_violations": 2,
          "contact_response": MARGIN, "contact_impact": 1.21, "hand_vibration": 0.5}  # fmt: skip
    assert space.objectives(sc) == [0.6, 1.05]
    cons = space.constraints(sc, s)
    assert len(cons) == len(space.constraint_names) == 6
    assert cons[0] == 0.0 and cons[1] == 2.0  # losses feasible, violations not
    assert cons[2] < 0  # eq. (32) with margin
    assert cons[3] == pytest.approx(0.0, abs=1e-12)  # exactly at the 10 % margin: feasible (<= 0)
    assert cons[4] == pytest.approx(math.log(1.1))  # impact 21 % over Table 1: infeasible
    assert cons[5] == pytest.approx(math.log(0.5))  # hand vibration halved: feasible


def test_the_space_comes_from_the_config():
    from agents.train_config import load_config

    base = LimiterParams.paper()

    def cfg(schedule: str, scenarios: list[str]) -> dict:
        c = load_config({"env": {"scenarios": scenarios}})
        c["optuna"]["schedule"] = schedule
        return c

    assert type(study_space(cfg("none", ["contact"]), base)) is OneSet
    assert type(study_space(cfg("two_mode", ["contact", "hand"]), base)) is TwoMode
    with pytest.raises(ConfigError, match=r"optuna\.schedule must be one of"):
        study_space(cfg("three_mode", ["contact", "hand"]), base)
    with pytest.raises(ConfigError, match=r"needs env\.scenarios with contact and hand"):
        study_space(cfg("two_mode", ["contact"]), base)
    with pytest.raises(ConfigError, match=r"optuna\.schedule must be one of"):
        load_config({"optuna": {"schedule": "bogus"}})


def test_the_response_bound_sets_the_two_mode_constraints():
    from agents.train_config import load_config

    c = load_config(
        {"env": {"scenarios": ["contact", "hand"]}, "optuna": {"schedule": "two_mode", "response_bound": 1.0}}
    )
    space = study_space(c, LimiterParams.paper())
    s = space.schedule(space.table1_point())
    sc = {"extra_contact_losses": 0, "extra_violations": 0, "contact_response": 1.05, "contact_impact": 0.9,
          "hand_vibration": 1.0}  # fmt: skip
    cons = space.constraints(sc, s)
    assert cons[3] == pytest.approx(math.log(1.05)) and cons[4] == pytest.approx(math.log(0.9))  # bound 1.0
    c["optuna"]["response_bound"] = 5.0
    with pytest.raises(ConfigError, match=r"optuna\.response_bound must be a number in \[0\.5, 2\]"):
        study_space(c, LimiterParams.paper())
