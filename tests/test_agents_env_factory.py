"""The tuning environment of a training config: its arguments, the environment, its contexts and action space."""

from __future__ import annotations

import numpy as np
import pytest

from admitgym.control.params import LimiterParams
from admitgym.envs.space import action_map
from agents.env_factory import context_sampler, env_kwargs, env_twins, make_env, space_of, table1_action
from agents.train_config import validate_config


def test_the_environment_follows_the_config_env_section():
    cfg = validate_config({"env": {"scenarios": ["hand"], "action_space": "wide"}})
    assert env_kwargs(cfg) == {"context_set": "train", "scenarios": ["hand"], "action_space": "wide"}
    env = make_env(cfg)
    try:
        _, info = env.reset(seed=0)
        assert info["context"]["scenario"] == "hand"
        assert env.action_space_name == "wide"
    finally:
        env.close()
    assert env_twins(cfg) == env_twins(validate_config({})) > 0  # the training twins, whatever the scenarios


def test_the_context_sampler_draws_the_config_scenarios_only():
    cs = context_sampler(validate_config({"env": {"scenarios": ["contact"]}}))
    rng = np.random.default_rng(0)
    assert {cs.sample(rng).scenario for _ in range(20)} == {"contact"}
    assert set(context_sampler(validate_config({})).scenarios) > {"contact"}


@pytest.mark.parametrize("space", ["box", "wide"])
def test_table1_action_is_in_the_box_and_exact_in_wide(space):
    assert space_of(validate_config({"env": {"action_space": space}})) == space
    a = table1_action(space)
    assert a.shape == (4,) and np.all(np.abs(a) <= 1.0)
    back = action_map(space).to_params(a, LimiterParams.paper(), 1).to_dict()
    paper = LimiterParams.paper().to_dict()
    if space == "wide":
        assert back == pytest.approx(paper)
    else:  # J sits just inside the box's lower edge; the other three are Table 1's
        assert {k: back[k] for k in ("Js", "Jy", "H")} == pytest.approx({k: paper[k] for k in ("Js", "Jy", "H")})


def test_no_action_space_means_the_box():
    assert space_of(validate_config({})) == "box"
