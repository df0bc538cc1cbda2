"""The environment's registration: the id, its entry points, idempotence, and ``gymnasium.make`` of it."""

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest
from gymnasium.envs.registration import load_env_creator

import admitgym.envs  # noqa: F401  (registers the environment)
from admitgym.envs.limiter_tuning import LimiterTuningEnv
from admitgym.envs.registration import ENV_ID, register_envs
from admitgym.envs.vector import make_vector_env

ROOT = Path(__file__).resolve().parent.parent


def test_the_spec_names_both_entry_points_and_one_step_episodes():
    spec = gym.spec(ENV_ID)
    assert (spec.namespace, spec.name, spec.version) == ("admitgym", "LimiterTuning", 0)
    assert spec.max_episode_steps == 1
    assert load_env_creator(spec.entry_point) is LimiterTuningEnv
    assert load_env_creator(spec.vector_entry_point) is make_vector_env


def test_registering_again_keeps_the_first_spec():
    before = gym.registry[ENV_ID]
    register_envs()
    register_envs()
    assert gym.registry[ENV_ID] is before


def test_register_envs_fills_an_empty_registry(monkeypatch):
    monkeypatch.delitem(gym.registry, ENV_ID)
    assert ENV_ID not in gym.registry
    register_envs()
    assert gym.registry[ENV_ID].entry_point == "admitgym.envs.limiter_tuning:LimiterTuningEnv"


def test_make_builds_the_tuning_environment_in_a_one_step_time_limit():
    env = gym.make(ENV_ID, scenarios=["contact"])
    try:
        assert isinstance(env.unwrapped, LimiterTuningEnv)
        assert env.spec.max_episode_steps == 1 and env.spec.kwargs == {"scenarios": ["contact"]}
        assert isinstance(env, gym.Wrapper)  # the TimeLimit (and Gymnasium's checkers) around it
    finally:
        env.close()


def test_an_unknown_keyword_is_refused_by_the_environment():
    with pytest.raises(TypeError, match="no_such_option"):
        gym.make(ENV_ID, no_such_option=1)


def test_the_module_prefix_imports_and_registers_in_a_fresh_interpreter():
    code = (
        "import gymnasium as gym, sys\n"
        "assert 'admitgym.envs' not in sys.modules\n"
        "env = gym.make('admitgym.envs:admitgym/LimiterTuning-v0', scenarios=['contact'])\n"
        "print(type(env.unwrapped).__name__)\n"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=ROOT, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "LimiterTuningEnv"
