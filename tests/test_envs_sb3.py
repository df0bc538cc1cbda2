"""stable-baselines3's VecEnv over the native vector environment: actions in any shape, one info per
sub-environment that agrees with the returned arrays, the next episodes' contexts in reset_infos, and the
per-sub-environment attribute and method calls."""

import numpy as np
import pytest

from admitgym.envs.context import Context
from admitgym.envs.limiter_tuning import LimiterTuningEnv
from admitgym.envs.sb3 import SB3VecEnv

# one-second contact episodes (before the pole is reached): the wrapper is under test, not the physics
SHORT = {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.0}}}


@pytest.fixture(scope="module")
def vec():
    venv = SB3VecEnv(num_envs=2, **SHORT)
    yield venv
    venv.close()


def stepped(venv, actions, seed=3):
    venv.seed(seed)
    venv.reset()
    venv.step_async(actions)
    return venv.step_wait()


def test_flat_actions_are_split_per_sub_environment(vec):
    actions = np.random.default_rng(0).uniform(-1, 1, (2, 4)).astype(np.float32)
    _, r_flat, _, infos_flat = stepped(vec, actions.reshape(-1))
    _, r_rows, _, infos_rows = stepped(vec, actions.astype(np.float64))  # any dtype: cast to float32
    assert vec._actions.shape == (2, 4) and vec._actions.dtype == np.float32
    np.testing.assert_array_equal(r_flat, r_rows)
    assert [i["params"] for i in infos_flat] == [i["params"] for i in infos_rows]
    assert infos_flat[0]["params"] != infos_flat[1]["params"]  # each row is its own sub-environment's


def test_each_info_is_its_ended_episode_and_reset_infos_the_next(vec):
    actions = np.array([[0.5, -0.5, 0.2, 0.0], [-0.3, 0.1, 0.0, 0.4]], dtype=np.float32)
    obs, rewards, dones, infos = stepped(vec, actions, seed=8)
    assert rewards.dtype == np.float32 and dones.dtype == bool and dones.all()
    for i, info in enumerate(infos):
        assert info["reward"] == pytest.approx(float(rewards[i]))
        assert info["TimeLimit.truncated"] is False  # terminated, never cut by a time limit
        next_ctx = Context(**vec.reset_infos[i]["context"])
        np.testing.assert_array_equal(obs[i], next_ctx.observation())  # the next episode's observation
        assert not any("final" in k for k in vec.reset_infos[i])


def test_the_same_seed_gives_the_same_step(vec):
    actions = np.zeros((2, 4), dtype=np.float32)
    a = stepped(vec, actions, seed=21)
    b = stepped(vec, actions, seed=21)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert [i["context"] for i in a[3]] == [i["context"] for i in b[3]]


def test_attributes_and_methods_reach_only_the_sub_environments_asked_for(vec):
    vec.set_attr("tag", "second", indices=[1])
    assert vec.get_attr("tag", indices=[1]) == ["second"]
    assert not hasattr(vec.venv.envs[0], "tag")
    vec.set_attr("tag", "all")
    assert vec.get_attr("tag") == ["all", "all"]
    (obs, _), = vec.env_method("reset", seed=4, indices=[0])  # fmt: skip
    np.testing.assert_array_equal(obs, LimiterTuningEnv(**SHORT).reset(seed=4)[0])
    assert vec.env_is_wrapped(LimiterTuningEnv, indices=[1]) == [True]  # the bare environments, no wrapper
