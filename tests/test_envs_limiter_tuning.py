"""The tuning environment: Gymnasium's and stable-baselines3's checkers, reward terms, vectorisation."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import admitgym.envs  # noqa: F401  (registers the environment)
from admitgym.control import LimiterParams
from admitgym.envs.action import ActionMap
from admitgym.envs.context import Context
from admitgym.envs.limiter_tuning import LimiterTuningEnv

FAST = {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}}


def test_gymnasium_and_sb3_checkers_pass():
    from gymnasium.utils.env_checker import check_env
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    env = gym.make("admitgym/LimiterTuning-v0", **FAST)
    check_env(env.unwrapped, skip_render_check=True)
    sb3_check_env(LimiterTuningEnv(**FAST), warn=True)


def test_table1_scores_zero_and_info_has_every_term():
    env = LimiterTuningEnv(context=Context(scenario="contact"), **FAST)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    _, r, terminated, truncated, info = env.step(ActionMap().to_action(LimiterParams.paper()))
    assert terminated and not truncated
    for key in ("reward_vibration", "reward_responsiveness", "reward_response_hinge", "reward_contact_loss",
                "reward_violation"):  # fmt: skip
        assert key in info
    # normalised by itself: the log-ratio terms and the hinge are 0 each, whatever the twin does
    assert info["reward_vibration"] == pytest.approx(0.0, abs=1e-9)
    assert info["reward_responsiveness"] == pytest.approx(0.0, abs=1e-9)
    assert info["reward_response_hinge"] == 0.0
    for key in (
        "vibration_measured",
        "noise_floor",
        "impact_ratio",
        "settling_s",
        "force_iae_s",
        "lag_error",
        "response",
    ):
        assert key in info["metrics"]
    assert info["metrics"]["response_kind"] == "force_iae_s"
    assert info["metrics"]["response"] == info["metrics"]["force_iae_s"]
    assert r == pytest.approx(sum(info[k] for k in info if k.startswith("reward_")))
    assert info["params"]["J"] == pytest.approx(300.0)


def test_reward_terms_follow_the_metrics():
    env = LimiterTuningEnv(context=Context(scenario="contact"), **FAST)
    env.reset(seed=0)
    # the far corner: J at 20x its floor, Jy = 0.98 J, Js = 20 J, H P = 1.02: close to the simple limiter
    _, r, _, _, info = env.step(np.array([1.0, 1.0, 1.0, -1.0]))
    m, ref = info["metrics"], info["reference"]
    assert info["reward_vibration"] == pytest.approx(-np.log(m["vibration"] / ref["vibration"]))
    lr = np.log(max(m["force_iae_s"], 0.01) / max(ref["force_iae_s"], 0.01))
    assert info["reward_responsiveness"] == pytest.approx(-lr)
    assert info["reward_response_hinge"] == pytest.approx(-10.0 * max(0.0, lr - np.log(1.1)))
    assert info["reward_violation"] == pytest.approx(-m["violations"] / 50)
    assert info["reward_contact_loss"] == pytest.approx(-float(m["contact_losses"]))
    assert info["params"]["J"] > 10 * 300.0  # the far corner is far from Table 1 ...
    assert m["vibration"] != ref["vibration"]  # ... so its rollout differs from the reference's
    assert r == pytest.approx(sum(info[k] for k in info if k.startswith("reward_")))


def test_reset_is_seeded_and_draws_contexts_from_the_yaml():
    env = LimiterTuningEnv()
    a = [env.reset(seed=7)[1]["context"] for _ in range(1)] + [env.reset()[1]["context"] for _ in range(5)]
    b = [env.reset(seed=7)[1]["context"] for _ in range(1)] + [env.reset()[1]["context"] for _ in range(5)]
    assert a == b
    assert {c["dead_time"] for c in a} <= {0.004, 0.005, 0.006, 0.007, 0.008}
    heldout = LimiterTuningEnv(context_set="heldout")
    c = heldout.reset(seed=1)[1]["context"]
    assert c["dead_time"] in (0.0045, 0.0055, 0.0065, 0.0075)
    far = LimiterTuningEnv(context_set="extrapolate").reset(seed=1)[1]["context"]
    assert far["dead_time"] in (0.003, 0.0095, 0.011)


def test_per_joint_variant_has_a_24_dim_action():
    env = LimiterTuningEnv(per_joint=True, scenarios=["circle"])
    assert env.action_space.shape == (24,)
    p = env.params_for(np.linspace(-1, 1, 24))
    assert p.n_joints == 6


def test_make_vec_and_subproc_vec_env():
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = gym.make_vec("admitgym/LimiterTuning-v0", num_envs=2, vectorization_mode="sync", **FAST)
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (2, 9)
    _, r, term, _, _ = vec.step(np.zeros((2, 4), dtype=np.float32))
    assert r.shape == (2,) and term.all()
    vec.close()
    sb = make_vec_env(LimiterTuningEnv, n_envs=2, seed=0, env_kwargs=FAST, vec_env_cls=SubprocVecEnv)
    sb.reset()
    _, r, done, infos = sb.step(np.zeros((2, 4), dtype=np.float32))
    assert done.all() and all("reward_vibration" in i for i in infos)
    sb.close()


def test_rgb_array_render(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "egl")
    env = LimiterTuningEnv(render_mode="rgb_array", render_size=(120, 160), **FAST)
    env.reset(seed=0)
    try:
        frame = env.render()
    except Exception as exc:  # pragma: no cover - no EGL/OSMesa on this machine
        pytest.skip(f"no offscreen OpenGL here: {exc}")
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8 and frame.std() > 0
    env.close()


def test_an_episode_too_short_for_its_statistics_window_is_an_error_not_a_nan_reward():
    from admitgym.errors import ConfigError

    env = LimiterTuningEnv(scenarios=["hand"], episode_overrides={"hand": {"duration": 1.8}})
    env.reset(seed=0)
    with pytest.raises(ConfigError, match=r"episode_overrides.hand.duration"):
        env.step(np.zeros(4))


def test_episodes_run_on_twins_drawn_from_the_ensemble_ranges(tmp_path):
    from admitgym.envs.context import CONTEXT_KEYS
    from admitgym.envs.limiter_tuning import LimiterTuningEnv
    from admitgym.sim.unknowns import load_unknowns

    env = LimiterTuningEnv()
    assert env.n_twins == 8
    seen = set()
    for seed in range(40):
        _, info = env.reset(seed=seed)
        seen.add(info["context"]["twin"])
    assert seen <= set(range(8)) and len(seen) > 4
    ctx = env.context
    ov = env.twin_overrides(ctx)
    assert ov and not set(ov) & set(CONTEXT_KEYS)  # what the agent observes is never drawn
    ranges = {p.key: p for p in load_unknowns().parameters}
    for key in ov:
        assert key in ranges
    other = env.twin_overrides(type(ctx)(**{**ctx.to_dict(), "twin": (ctx.twin + 1) % 8}))
    assert other != ov
    again = LimiterTuningEnv()
    again.reset(seed=seed)
    assert again.twin_overrides(again.context) == ov  # the drawn twins are reproducible
    off = tmp_path / "env.yaml"
    text = open("configs/envs/limiter_tuning.yaml").read().replace("twins: 8", "twins: 0")
    off.write_text(text)
    plain = LimiterTuningEnv(config=off)
    _, info = plain.reset(seed=0)
    assert plain.n_twins == 0 and info["context"]["twin"] == -1
