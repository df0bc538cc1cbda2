"""The tuners on the native vector environment (``vector: native``): the same episodes as single environments
and as ``vector: subproc``, the budget, PPO and SAC runs, and a clean stop on Ctrl-C."""

from __future__ import annotations

import csv
import json
import signal

import numpy as np
import pytest

import agents
from admitgym.envs.context import Context
from admitgym.envs.vector import LimiterTuningVectorEnv
from agents.episode_runner import EpisodeRunner
from agents.train_config import validate_config

FAST = {
    "scenarios": ["contact", "hand"],
    "episode_overrides": {"contact": {"duration": 1.8}, "hand": {"duration": 2.6}},
}
CTXS = [
    Context(scenario="contact", dead_time=0.0045),
    Context(scenario="hand", dead_time=0.008, bandwidth_hz=25.0),
    Context(scenario="contact", dead_time=0.0055, stiffness_class="soft"),
]


def _cfg(**kw):
    return validate_config({"env": FAST, **kw})


def _run(cfg, out, actions, contexts=None, budget=1000, seed=4):
    out.mkdir()
    runner = EpisodeRunner(cfg, out, seed, budget, progress=False)
    try:
        return runner.run_many(actions, contexts), runner.simulated, runner.episode
    finally:
        runner.close()


def _rows(path):
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def test_native_runner_gives_the_single_environments_episodes_bit_for_bit(tmp_path):
    actions = list(np.random.default_rng(0).uniform(-1, 1, (7, 4)))
    contexts = [CTXS[i % 3] for i in range(7)]
    native, sims, n = _run(_cfg(n_envs=3, vector="native"), tmp_path / "n", actions, contexts)
    single, _, _ = _run(_cfg(n_envs=1, vector="subproc"), tmp_path / "s", actions, contexts)
    assert n == 7 and len(native) == len(single) == 7  # the last step padded (two discarded episodes)
    assert sims == 9 + 3  # 3 steps of 3 rollouts, and 3 contexts' references (one cache for all sub-envs)
    for (r_n, i_n), (r_s, i_s) in zip(native, single):
        assert r_n == r_s  # bit for bit
        assert i_n["metrics"] == i_s["metrics"] and i_n["reference"] == i_s["reference"]
        assert i_n["context"] == i_s["context"] and i_n["params"] == i_s["params"]
        for k in ("reward_vibration", "reward_responsiveness", "vibration_ratio", "responsiveness_ratio"):
            assert i_n[k] == i_s[k]
    assert _rows(tmp_path / "n" / "history.csv") == _rows(tmp_path / "s" / "history.csv")


def test_native_runner_draws_the_contexts_of_the_subprocess_runner(tmp_path):
    actions = list(np.random.default_rng(1).uniform(-1, 1, (4, 4)))
    native, _, _ = _run(_cfg(n_envs=2, vector="native"), tmp_path / "n", actions)
    subproc, _, _ = _run(_cfg(n_envs=2, vector="subproc"), tmp_path / "p", actions)
    assert [r for r, _ in native] == [r for r, _ in subproc]
    rows = _rows(tmp_path / "n" / "history.csv")
    assert rows == _rows(tmp_path / "p" / "history.csv")
    assert len({(r["scenario"], r["dead_time"], r["stiffness_class"]) for r in rows}) > 1  # drawn, not one context


@pytest.mark.parametrize("budget", [5, 11, 14])
def test_native_runner_never_exceeds_its_budget(tmp_path, budget):
    runner = EpisodeRunner(_cfg(n_envs=4, vector="native"), tmp_path, 0, budget, progress=False)
    try:
        out = runner.run_many([np.zeros(4)] * 20, [CTXS[i % 2] for i in range(20)])
        assert runner.simulated <= budget
        # a step needs 2 x 4 rollouts left; the first runs 4 episodes and 2 references, later ones 4
        assert len(out) == runner.episode == {5: 0, 11: 4, 14: 8}[budget]
        assert runner.simulated == {5: 0, 11: 6, 14: 10}[budget] == runner.episode + runner.references
    finally:
        runner.close()


SB3_CFG = {
    "n_envs": 2,
    "vector": "native",
    "checkpoint_every": 8,
    "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
    "ppo": {"n_steps": 4, "batch_size": 8, "n_epochs": 1},
    "sac": {"learning_starts": 4, "batch_size": 8},
    "selection": {"top": 1, "contexts": 2},
}


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_ppo_and_sac_train_on_the_native_vector_env(tmp_path, algo):
    from admitgym.envs.limiter_tuning import LimiterTuningEnv

    best = agents.tune(algo, {**SB3_CFG, "episodes": 40}, tmp_path, seed=3, progress=False)
    saved = json.loads((tmp_path / "best.json").read_text())
    assert saved["method"] == algo and saved["reward"] == best["reward"] and (tmp_path / "policy.zip").exists()
    n = best["num_timesteps"]
    rows = _rows(tmp_path / "history.csv")
    assert n >= 16 and [int(r["episode"]) for r in rows] == list(range(1, n + 1))
    budget = json.loads((tmp_path / "budget.json").read_text())
    assert budget["episodes"] == n and budget["references"] >= 1  # the training's contexts' references counted
    assert best["budget"]["search"] == n and best["budget"]["references"] == budget["references"]
    assert best["budget"]["total"] <= 40
    for i in range(2):  # sub-environment i seeded seed + i, as a single environment
        ctx = LimiterTuningEnv(**SB3_CFG["env"]).reset(seed=3 + i)[1]["context"]
        assert float(rows[i]["dead_time"]) == ctx["dead_time"] and float(rows[i]["payload"]) == ctx["payload"]


def test_ppo_on_native_sees_what_it_sees_on_subprocesses(tmp_path):
    cfg = {**SB3_CFG, "episodes": 40}
    agents.tune("ppo", cfg, tmp_path / "n", seed=5, progress=False)
    agents.tune("ppo", {**cfg, "vector": "subproc"}, tmp_path / "p", seed=5, progress=False)
    a, b = _rows(tmp_path / "n" / "history.csv"), _rows(tmp_path / "p" / "history.csv")
    k = min(len(a), len(b))
    assert k >= 16 and a[:k] == b[:k]  # same contexts, same actions, same rewards (the budgets may end apart)


def test_ctrl_c_stops_native_training_at_a_step_boundary(tmp_path, monkeypatch):
    step = LimiterTuningVectorEnv.step
    calls = []

    def interrupted(self, actions):
        calls.append(1)
        if len(calls) == 6:
            signal.raise_signal(signal.SIGINT)  # as a terminal's Ctrl-C, in the middle of a step
        return step(self, actions)

    monkeypatch.setattr(LimiterTuningVectorEnv, "step", interrupted)
    with pytest.raises(KeyboardInterrupt):
        agents.tune("ppo", {**SB3_CFG, "episodes": 60}, tmp_path, seed=0, progress=False)
    assert len(calls) == 6  # the step finished, then training stopped
    assert [int(r["episode"]) for r in _rows(tmp_path / "history.csv")] == list(range(1, 13))
    assert (tmp_path / "checkpoints" / "model_8_steps.zip").exists() and not (tmp_path / "model.zip").exists()
    monkeypatch.setattr(LimiterTuningVectorEnv, "step", step)
    best = agents.tune("ppo", {**SB3_CFG, "episodes": 60}, tmp_path, seed=0, resume=True, progress=False)
    m = best["num_timesteps"]
    assert m > 12 and [int(r["episode"]) for r in _rows(tmp_path / "history.csv")] == list(range(1, m + 1))
