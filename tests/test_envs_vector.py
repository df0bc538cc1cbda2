"""The native vector environment: Gymnasium's vector conventions, stable-baselines3's VecEnv, and the same
rewards as N single environments with the same seeds."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import admitgym.envs  # noqa: F401  (registers the environment)
from admitgym.envs.limiter_tuning import LimiterTuningEnv
from admitgym.envs.vector import LimiterTuningVectorEnv

# contact and hand contexts, short episodes; the config's twins (unknowns) stay on
FAST = {
    "scenarios": ["contact", "hand"],
    "episode_overrides": {"contact": {"duration": 1.8}, "hand": {"duration": 2.6}},
}


def make(n: int = 3) -> LimiterTuningVectorEnv:
    venv = gym.make_vec("admitgym/LimiterTuning-v0", num_envs=n, vectorization_mode="vector_entry_point", **FAST)
    assert isinstance(venv, LimiterTuningVectorEnv)
    return venv


def test_same_rewards_and_infos_as_single_environments_with_the_same_seeds():
    n, steps = 3, 2
    venv = make(n)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (steps, n, 4)).astype(np.float32)
    obs, _ = venv.reset(seed=11)
    got_r, got_obs, got_info = [], [obs], []
    for k in range(steps):
        obs, r, term, trunc, infos = venv.step(actions[k])
        assert term.all() and not trunc.any()
        got_r.append(r)
        got_obs.append(obs)
        got_info.append(infos["final_info"])
    for i in range(n):
        env = LimiterTuningEnv(**FAST)
        o, _ = env.reset(seed=11 + i)
        assert np.array_equal(o, got_obs[0][i])
        for k in range(steps):
            _, r, _, _, info = env.step(actions[k, i])
            assert r == got_r[k][i]  # bit for bit: the same rollouts, the same metrics
            assert info["metrics"]["vibration"] == got_info[k]["metrics"]["vibration"][i]
            assert info["reference"]["responsiveness"] == got_info[k]["reference"]["responsiveness"][i]
            assert info["context"]["scenario"] == got_info[k]["context"]["scenario"][i]
            o, _ = env.reset()
            assert np.array_equal(o, got_obs[k + 1][i])  # the next context, drawn as the single env draws it
    scen = {s for info in got_info for s in info["context"]["scenario"]}
    assert scen == {"contact", "hand"}  # both scenarios in the batches (seeded draw)


def test_gymnasium_vector_conventions():
    venv = make(2)
    assert venv.metadata["autoreset_mode"] is AutoresetMode.SAME_STEP
    assert venv.single_action_space == LimiterTuningEnv(**FAST).action_space
    obs, infos = venv.reset(seed=3)
    assert venv.observation_space.contains(obs) and obs.shape == (2, 9)
    assert infos["_context"].all() and len(infos["context"]["scenario"]) == 2  # a dict of arrays, with masks
    again, _ = venv.reset(seed=3)
    assert np.array_equal(obs, again)  # seeded
    a = venv.action_space.sample()
    obs2, r, term, trunc, infos = venv.step(a)
    assert r.shape == (2,) and r.dtype == np.float64 and term.dtype == bool and trunc.dtype == bool
    assert venv.observation_space.contains(obs2)
    assert np.array_equal(np.stack(infos["final_obs"]), obs)  # the ended episodes' observations
    for key in ("reward", "reward_vibration", "reward_responsiveness", "reward_contact_loss", "reward_violation"):
        assert infos["final_info"][key].shape == (2,)
    assert np.allclose(infos["final_info"]["reward"], r)
    obs2[:] = -1  # the returned arrays are not the environment's own buffers
    assert venv.observation_space.contains(venv.reset(seed=3)[0])
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((3, 4)))
    # Gymnasium's vector wrappers accept it
    stats = gym.wrappers.vector.RecordEpisodeStatistics(make(2))
    stats.reset(seed=0)
    _, r, *_, infos = stats.step(stats.action_space.sample())
    assert np.allclose(infos["episode"]["r"], r) and (infos["episode"]["l"] == 1).all()
    venv.close()


def test_stable_baselines3_vecenv():
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecCheckNan, VecMonitor

    from admitgym.envs.sb3 import SB3VecEnv

    venv = SB3VecEnv(num_envs=2, **FAST)
    venv.seed(5)
    obs = venv.reset()
    assert obs.shape == (2, 9)
    single = LimiterTuningEnv(**FAST)
    assert np.array_equal(obs[1], single.reset(seed=6)[0])
    checked = VecCheckNan(VecMonitor(venv), raise_exception=True)
    checked.reset()
    _, rewards, dones, infos = checked.step(np.zeros((2, 4), dtype=np.float32))
    assert dones.all() and rewards.dtype == np.float32
    for info in infos:
        assert info["terminal_observation"].shape == (9,) and not info["TimeLimit.truncated"]
        assert "episode" in info and info["episode"]["l"] == 1
        assert set(info["params"]) >= {"J", "Js", "Jy", "H"}
    assert venv.get_attr("n_joints") == [1, 1] and venv.env_is_wrapped(gym.Wrapper) == [False, False]
    model = PPO("MlpPolicy", venv, n_steps=2, batch_size=4, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=4)
    venv.close()


def test_a_context_seen_again_reuses_twins_with_the_same_results():
    from admitgym.envs.context import Context

    ctx = Context(scenario="contact", dead_time=0.0055)
    venv = LimiterTuningVectorEnv(num_envs=2, context=ctx, **FAST)
    single = LimiterTuningEnv(context=ctx, **FAST)
    venv.reset(seed=0)
    single.reset(seed=0)
    actions = np.random.default_rng(1).uniform(-1, 1, (3, 2, 4)).astype(np.float32)
    for a in actions:  # both sub-environments and the reference share one context: three twins, then reused
        _, r, *_ = venv.step(a)
        assert [single.step(x)[1] for x in a] == r.tolist()
    assert sum(len(v) for v in venv._pool._free.values()) == 3


def test_per_sub_environment_reset_options_pin_contexts_and_draw_nothing():
    from admitgym.envs.context import Context

    c0, c1 = Context(scenario="contact", dead_time=0.0045), Context(scenario="hand", dead_time=0.008)
    venv = make(3)
    venv.reset(seed=2)
    obs, infos = venv.reset(options=[{"context": c0}, None, {"context": c1.to_dict()}])
    assert np.array_equal(obs[0], c0.observation()) and np.array_equal(obs[2], c1.observation())
    assert infos["context"]["scenario"].tolist() == ["contact", infos["context"]["scenario"][1], "hand"]
    singles = [LimiterTuningEnv(**FAST) for _ in range(3)]
    for i, env in enumerate(singles):
        env.reset(seed=2 + i)
    assert np.array_equal(obs[1], singles[1].reset()[0])  # sub-env 1 drew its next context, as a single env does
    a = np.random.default_rng(4).uniform(-1, 1, (3, 4)).astype(np.float32)
    next_obs, r, *_ = venv.step(a)
    for i, (env, ctx) in enumerate(zip(singles, [c0, None, c1])):
        if ctx is not None:
            env.reset(options={"context": ctx})
        assert env.step(a[i])[1] == r[i]
        assert np.array_equal(env.reset()[0], next_obs[i])  # pinning consumed no draw
    with pytest.raises(ValueError, match="options"):
        venv.reset(options=[None, None])


def test_simulated_episodes_count_every_rollout_with_one_reference_per_new_context():
    from admitgym.envs.context import Context

    ctx = Context(scenario="contact", dead_time=0.0055)
    venv = make(3)
    assert venv.simulated_episodes == 0
    venv.reset(options=[{"context": ctx}, {"context": ctx}, {"context": Context(scenario="contact")}])
    venv.step(np.zeros((3, 4), dtype=np.float32))
    assert venv.simulated_episodes == 3 + 2  # three episodes, two new contexts' Table 1 references
    assert [e.simulated_episodes for e in venv.envs] == [2, 1, 2]  # a reference counted where it was first needed
    venv.reset(options={"context": ctx})
    venv.step(np.zeros((3, 4), dtype=np.float32))
    assert venv.simulated_episodes == 5 + 3  # the reference is cached now

    from admitgym.envs.sb3 import SB3VecEnv

    sb3 = SB3VecEnv(venv)
    assert sum(sb3.get_attr("simulated_episodes")) == venv.simulated_episodes
    sb3.set_options([{"context": ctx}, None, {"context": Context(scenario="hand")}])
    obs = sb3.reset()
    assert np.array_equal(obs[0], ctx.observation()) and np.array_equal(obs[2], Context(scenario="hand").observation())
