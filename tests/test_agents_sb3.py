"""PPO on a tiny budget: the run directory, resume after an interruption, and policy_action."""

from __future__ import annotations

import csv
import json

import numpy as np

import agents
from admitgym.envs.context import Context
from agents.common import HISTORY_COLUMNS
from agents.sb3 import policy_action

CFG = {
    "episodes": 48,
    "n_envs": 1,
    "checkpoint_every": 16,
    "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
    "ppo": {"n_steps": 16, "batch_size": 16, "n_epochs": 2},
}


def _episodes(path):
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames) == HISTORY_COLUMNS
        return [int(r["episode"]) for r in reader]


def test_ppo_trains_and_resumes_after_an_interruption(tmp_path):
    best = agents.tune("ppo", CFG, tmp_path, seed=1, progress=False)
    assert _episodes(tmp_path / "history.csv") == list(range(1, 49))
    assert sorted(p.name for p in (tmp_path / "checkpoints").glob("*.zip")) == [
        "model_16_steps.zip", "model_32_steps.zip", "model_48_steps.zip",
    ]  # fmt: skip
    assert (tmp_path / "model.zip").exists() and any((tmp_path / "tb").rglob("events.out.tfevents.*"))
    assert best["method"] == "ppo" and best["num_timesteps"] == 48 and len(best["action"]) == 4
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["method"] == "ppo" and run["episodes"] == 48 and run["config"]["algo"] == "ppo"

    # the action for an observation is the deterministic policy's, and best.json's is the one for its context
    ctx = Context(**best["context"])
    a = policy_action(tmp_path, ctx.observation())
    assert a.shape == (4,) and np.all(np.abs(a) <= 1)
    assert np.allclose(a, best["action"], atol=1e-6)

    # interrupted after the 32-episode checkpoint: the final model and the last checkpoint never got written
    (tmp_path / "model.zip").unlink()
    (tmp_path / "model.json").unlink()
    (tmp_path / "checkpoints" / "model_48_steps.zip").unlink()
    best2 = agents.tune("ppo", {**CFG, "episodes": 80}, tmp_path, seed=1, resume=True, progress=False)
    assert best2["num_timesteps"] == 80
    assert _episodes(tmp_path / "history.csv") == list(range(1, 81))  # no gap, no duplicate
    assert json.loads((tmp_path / "model.json").read_text())["num_timesteps"] == 80
    assert (tmp_path / "checkpoints" / "model_64_steps.zip").exists()

    # resuming a finished run does nothing more
    best3 = agents.tune("ppo", {**CFG, "episodes": 80}, tmp_path, seed=1, resume=True, progress=False)
    assert best3["num_timesteps"] == 80 and _episodes(tmp_path / "history.csv") == list(range(1, 81))


def test_sac_trains_and_resumes_with_its_replay_buffer(tmp_path):
    cfg = {**CFG, "episodes": 16, "checkpoint_every": 8, "sac": {"learning_starts": 8, "batch_size": 8}}
    best = agents.tune("sac", cfg, tmp_path, seed=0, progress=False)
    assert best["method"] == "sac" and best["num_timesteps"] == 16
    assert (tmp_path / "checkpoints" / "model_replay_buffer_8_steps.pkl").exists()
    (tmp_path / "model.zip").unlink()
    (tmp_path / "checkpoints" / "model_16_steps.zip").unlink()
    best = agents.tune("sac", {**cfg, "episodes": 24}, tmp_path, seed=0, resume=True, progress=False)
    assert best["num_timesteps"] == 24 and _episodes(tmp_path / "history.csv") == list(range(1, 25))
    assert policy_action(tmp_path, Context()).shape == (4,)
