"""The tuners' one search space: every point valid, a round trip, Table 1 interior, and the env's option."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from admitgym.control.params import LimiterParams
from admitgym.envs.action import ActionMap
from admitgym.envs.space import (
    J_RANGE,
    UNIT_KEYS,
    WideMap,
    action_map,
    params_from_unit,
    table1_unit,
    unit_from_params,
)

unit = st.lists(st.floats(0.0, 1.0), min_size=4, max_size=4)
action = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4)


@settings(max_examples=300, deadline=None)
@given(unit)
def test_every_unit_point_is_a_valid_set(u):
    p = params_from_unit(np.array(u))  # LimiterParams itself rejects an invalid set
    assert p.Jy < p.J < p.Js
    assert p.P >= p.A / p.J - p.T  # eq. (32)
    assert p.H >= 1.0 / p.P
    assert J_RANGE[0] * (1 - 1e-12) <= p.J <= J_RANGE[1] * (1 + 1e-12)
    assert p.H * p.T / (1 + p.H * p.T) <= 0.99 + 1e-12  # h stays below its top


@settings(max_examples=300, deadline=None)
@given(unit)
def test_round_trip_unit_params_unit(u):
    back = unit_from_params(params_from_unit(np.array(u)))
    assert [back[k] for k in UNIT_KEYS] == pytest.approx(u, abs=1e-9)


@settings(max_examples=100, deadline=None)
@given(action)
def test_wide_map_round_trip_and_validity(x):
    wm = WideMap()
    p = wm.to_params(np.array(x), LimiterParams.paper())
    assert p.Jy < p.J < p.Js and p.P >= p.A / p.J - p.T
    assert wm.to_action(p) == pytest.approx(x, abs=1e-9)


def test_table1_is_interior_here_and_on_the_box_edge_there():
    u = table1_unit()
    assert np.all(u > 0.05) and np.all(u < 0.95)
    q = params_from_unit(u)
    assert (q.J, q.Js, q.Jy, q.H, q.P) == pytest.approx((300.0, 500.0, 30.0, 3000.0, 0.015))
    # hand-derived: J = 100 * 60^u0 = 300 -> u0 = ln 3 / ln 60
    assert u[0] == pytest.approx(np.log(3.0) / np.log(60.0))
    x_box = ActionMap().to_action(LimiterParams.paper())
    assert x_box[0] < -0.98  # the old box's J floor binds at Table 1


def test_below_table1s_floor_p_grows_to_keep_eq32():
    low = params_from_unit(np.array([0.0, 0.5, 0.5, 0.5]))
    assert low.J == pytest.approx(100.0)
    assert low.P == pytest.approx(1.001 * (5.0 / 100.0 - 0.002))  # A / J - T with the 0.1 % margin


def test_action_map_names_a_bad_space():
    assert isinstance(action_map("box"), ActionMap) and isinstance(action_map("wide"), WideMap)
    with pytest.raises(ValueError, match="'narrow'"):
        action_map("narrow")


def test_the_env_uses_the_wide_space_on_request_and_counts_its_rollouts():
    from admitgym.envs.limiter_tuning import LimiterTuningEnv

    fast = {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.5}}}
    env = LimiterTuningEnv(action_space="wide", **fast)
    assert LimiterTuningEnv(**fast).action_map == ActionMap()  # the default stays the box
    env.reset(seed=0)
    x = WideMap().to_action(LimiterParams.paper()).astype(np.float32)
    _, r, *_, info = env.step(x)
    assert info["params"]["J"] == pytest.approx(300.0, rel=1e-5)
    assert env.simulated_episodes == 2  # the episode and Table 1's reference on a new context
    assert r == pytest.approx(-info["metrics"]["contact_losses"] - info["metrics"]["violations"] / 50, abs=1e-3)
    env.reset(options={"context": env.context})
    env.step(x)
    assert env.simulated_episodes == 3  # the reference is cached now
