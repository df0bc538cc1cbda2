"""PPO on a tiny budget: the run directory, resume after an interruption, and policy_action."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import agents
from admitgym.envs.context import Context
from agents.history import HISTORY_COLUMNS
from agents.sb3 import policy_action

CFG = {
    "episodes": 80,
    "n_envs": 1,
    "checkpoint_every": 16,
    "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
    "ppo": {"n_steps": 16, "batch_size": 16, "n_epochs": 2},
    "selection": {"top": 2, "contexts": 2},
}


def _episodes(path):
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        assert tuple(reader.fieldnames) == HISTORY_COLUMNS
        return [int(r["episode"]) for r in reader]


@pytest.mark.parametrize("vector", ["native", "subproc"])
def test_ppo_trains_and_resumes_after_an_interruption(tmp_path, vector):
    cfg = {**CFG, "vector": vector}
    best = agents.tune("ppo", cfg, tmp_path, seed=1, progress=False)
    n = best["num_timesteps"]
    assert _episodes(tmp_path / "history.csv") == list(range(1, n + 1))
    assert best["budget"]["search"] == n and best["budget"]["total"] <= 80  # references counted too
    ckpts = sorted(int(p.name.split("_")[1]) for p in (tmp_path / "checkpoints").glob("model_*_steps.zip"))
    assert ckpts[:2] == [16, 32] and ckpts == list(range(16, n + 1, 16))
    assert (tmp_path / "model.zip").exists() and any((tmp_path / "tb").rglob("events.out.tfevents.*"))
    assert best["method"] == "ppo" and len(best["action"]) == 4 and (tmp_path / "policy.zip").exists()
    assert all(s["label"].startswith("policy at") for s in best["selection_scores"])
    run = json.loads((tmp_path / "run.json").read_text())
    assert run["method"] == "ppo" and run["episodes"] == 80 and run["config"]["algo"] == "ppo"

    # the action for an observation is the selected policy's, and best.json's is the one at its context
    ctx = Context(**best["context"])
    assert ctx == Context()  # the nominal context, not one of the training draws
    a = policy_action(tmp_path, ctx.observation())
    assert a.shape == (4,) and np.all(np.abs(a) <= 1)
    assert np.allclose(a, best["action"], atol=1e-6)

    # interrupted after the 32-episode checkpoint: the final model and later checkpoints never got written
    (tmp_path / "model.zip").unlink()
    (tmp_path / "model.json").unlink()
    for k in ckpts[2:]:
        (tmp_path / "checkpoints" / f"model_{k}_steps.zip").unlink()
    best2 = agents.tune("ppo", {**cfg, "episodes": 120}, tmp_path, seed=1, resume=True, progress=False)
    m = best2["num_timesteps"]
    assert m > 32 and _episodes(tmp_path / "history.csv") == list(range(1, m + 1))  # no gap, no duplicate
    assert best2["budget"]["search"] >= m  # the episodes lost since the checkpoint were simulated too
    assert best2["budget"]["total"] <= 120
    assert json.loads((tmp_path / "model.json").read_text())["num_timesteps"] == m

    # resuming a finished run does nothing more
    best3 = agents.tune("ppo", {**cfg, "episodes": 120}, tmp_path, seed=1, resume=True, progress=False)
    assert best3["num_timesteps"] == m and _episodes(tmp_path / "history.csv") == list(range(1, m + 1))


def test_sac_trains_and_resumes_with_its_replay_buffer(tmp_path):
    cfg = {**CFG, "episodes": 40, "checkpoint_every": 8, "sac": {"learning_starts": 8, "batch_size": 8}}
    best = agents.tune("sac", cfg, tmp_path, seed=0, progress=False)
    n = best["num_timesteps"]
    assert best["method"] == "sac" and n >= 16 and best["budget"]["total"] <= 40
    assert (tmp_path / "checkpoints" / "model_replay_buffer_8_steps.pkl").exists()
    (tmp_path / "model.zip").unlink()
    for p in (tmp_path / "checkpoints").glob("model_*_steps.zip"):
        if int(p.name.split("_")[1]) > 8:
            p.unlink()
    best = agents.tune("sac", {**cfg, "episodes": 60}, tmp_path, seed=0, resume=True, progress=False)
    m = best["num_timesteps"]
    assert m > 8 and _episodes(tmp_path / "history.csv") == list(range(1, m + 1))
    assert policy_action(tmp_path, Context()).shape == (4,)
