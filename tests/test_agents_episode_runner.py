"""EpisodeRunner: the black-box tuners' episodes, in one process or on parallel environments, within the budget."""

from __future__ import annotations

import json

import numpy as np
from tiny_runs import TINY
from tiny_runs import csv_rows as _rows

import agents
from agents.env_factory import table1_action
from agents.episode_runner import EpisodeRunner


def test_random_search_on_two_parallel_envs_is_seeded_and_sees_the_ppo_contexts(tmp_path):
    cfg = {**TINY, "episodes": 30, "n_envs": 2, "random": {"repeats": 2}}
    for name in ("a", "b"):
        agents.tune("random", cfg, tmp_path / name, seed=9, progress=False)
    a, b = (_rows(tmp_path / n / "history.csv")[1] for n in ("a", "b"))
    best = json.loads((tmp_path / "a" / "best.json").read_text())
    assert a == b and [int(r["episode"]) for r in a] == list(range(1, best["budget"]["search"] + 1))
    assert len(a) >= 4 and a[0]["J"] == a[1]["J"] and a[2]["J"] == a[3]["J"] != a[0]["J"]  # 2 episodes each
    assert best["budget"]["total"] <= 30


def test_the_runner_stops_where_the_budget_would_be_exceeded(tmp_path):
    runner = EpisodeRunner(TINY, tmp_path, seed=1, budget=5, progress=False)
    try:
        results = runner.run_many([table1_action()] * 4)
        # each episode may need its Table 1 reference (2 rollouts): at most 5 // 2 fit, never more than the budget
        assert 1 <= len(results) <= 2 and runner.simulated <= 5 and runner.left == 5 - runner.simulated
        assert runner.episode == len(results) and runner.references == runner.simulated - len(results)
        assert all(np.isfinite(r) for r, _ in results)
    finally:
        runner.close()
    rows = _rows(tmp_path / "history.csv")[1]
    assert [int(r["episode"]) for r in rows] == list(range(1, len(results) + 1))
