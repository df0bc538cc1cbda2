"""CMA-ES improves on its first generation (on the twin's reward, and on a synthetic landscape)."""

from __future__ import annotations

import csv

import numpy as np

import agents
from agents import cmaes


class _FakeRunner:
    """Stands in for the twin: a smooth 4-D bowl with its optimum inside the box, plus a little noise."""

    def __init__(self, cfg, out, seed, budget, progress=True):
        self.budget, self.episode, self.n_envs, self.references = budget, 0, 1, 0
        self.rng = np.random.default_rng(seed)
        self.rewards = []

    @property
    def left(self):
        return self.budget - self.episode

    def run(self, action):
        self.episode += 1
        x = np.asarray(action) - np.array([0.5, -0.3, 0.2, 0.6])
        r = -float(x @ x) + 0.01 * self.rng.standard_normal()
        self.rewards.append(r)
        _FakeRunner.last = self
        return r, {"reward": r, "vibration_ratio": 1.0, "responsiveness_ratio": 1.0}

    def run_many(self, actions, contexts=None):
        return [self.run(a) for a in actions[: self.left]]

    def close(self):
        pass


def _best_estimate(cfg, cands, seed, out, progress=False):
    """Stands in for the selection: the candidate with the best estimate, no re-scoring."""
    c = max(cands, key=lambda c: c.estimate)
    return {"candidate": c, "reward": c.estimate, "vibration_ratio": 1.0, "responsiveness_ratio": 1.0,
            "episodes": 0, "contexts": 0, "table1_reward": 0.0, "scores": [], "rule": "best estimate"}  # fmt: skip


def test_cmaes_converges_on_a_synthetic_bowl(tmp_path, monkeypatch):
    monkeypatch.setattr(cmaes, "EpisodeRunner", _FakeRunner)
    monkeypatch.setattr(cmaes, "select", _best_estimate)
    cfg = agents.load_config(
        {"cmaes": {"popsize": 8, "sigma0": 0.3, "repeats": 1}, "selection": {"top": 1, "contexts": 1}}
    )
    best = cmaes.run(cfg, tmp_path, episodes=240, seed=0, progress=False)
    r = np.array(_FakeRunner.last.rewards)
    assert r[-8:].mean() > r[:8].mean() + 0.3
    assert np.allclose(best["action"], [0.5, -0.3, 0.2, 0.6], atol=0.15)


def test_cmaes_on_the_twin_improves_on_its_first_generation(tmp_path):
    cfg = {
        "episodes": 40,
        "n_envs": 1,
        "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
        "cmaes": {"popsize": 4, "sigma0": 0.5, "x0": "center", "repeats": 1},
        "selection": {"top": 2, "contexts": 2},
    }
    best = agents.tune("cmaes", cfg, tmp_path, seed=0, progress=False)
    with (tmp_path / "history.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    rewards = [float(r["reward"]) for r in rows]
    assert len(rows) == best["budget"]["search"] == 4 * best["generations"]
    assert best["generations"] >= 4
    assert max(s["estimate"] for s in best["selection_scores"]) >= max(rewards[:4])
    keys = ("scenario", "dead_time", "bandwidth_hz", "stiffness_class", "pole_stiffness", "payload")
    first_gen = {tuple(r[k] for k in keys) for r in rows[:4]}
    assert len(first_gen) == 1  # common random numbers: a generation shares its context
