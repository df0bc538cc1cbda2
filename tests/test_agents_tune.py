"""``agents.tune``: a method's run directory (run.json, history.csv, best.json), seeded, on tiny budgets."""

from __future__ import annotations

import json

import numpy as np
import pytest
from tiny_runs import TINY
from tiny_runs import csv_rows as _rows

import agents
from admitgym.configio import config_hash
from admitgym.errors import ConfigError
from agents.history import HISTORY_COLUMNS


def test_unknown_method_is_rejected(tmp_path):
    with pytest.raises(ConfigError, match="method"):
        agents.tune("bayes", TINY, tmp_path)


@pytest.mark.parametrize("method", ["random", "cmaes"])
def test_black_box_tuner_writes_the_run_directory(tmp_path, method):
    best = agents.tune(method, TINY, tmp_path / "a", seed=3, progress=False)
    d = tmp_path / "a"
    cols, rows = _rows(d / "history.csv")
    assert tuple(cols) == HISTORY_COLUMNS
    assert [int(r["episode"]) for r in rows] == list(range(1, best["budget"]["search"] + 1))
    assert all(r["scenario"] == "contact" for r in rows)
    assert best["budget"]["total"] <= 30
    run = json.loads((d / "run.json").read_text())
    assert run["method"] == method and run["episodes"] == 30 and run["seed"] == 3
    assert run["config_hash"] == config_hash(run["config"]) and run["wall_s"] > 0 and run["finished"]
    assert json.loads((d / "best.json").read_text()) == best
    assert best["method"] == method and len(best["action"]) == 4 and np.isfinite(best["reward"])
    p = best["params"]
    assert p["Jy"] < p["J"] < p["Js"] and p["H"] >= 1 / p["P"]
    rewards = [float(r["reward"]) for r in rows]
    # the selection rule: the top 2 by the tuner's estimate, re-scored on 2 common contexts, the best there
    assert best["n_episodes"] == 2 and len(best["selection_scores"]) == 2
    assert max(s["estimate"] for s in best["selection_scores"]) == pytest.approx(max(rewards))
    assert best["reward"] == pytest.approx(max(s["reward"] for s in best["selection_scores"]))
    if method == "random":
        assert float(rows[0]["J"]) == pytest.approx(300.0, rel=1e-6)  # candidate 0 is Table 1

    # the same seed gives the same history
    agents.tune(method, TINY, tmp_path / "b", seed=3, progress=False)
    assert _rows(tmp_path / "b" / "history.csv") == (cols, rows)
    agents.tune(method, TINY, tmp_path / "c", seed=4, progress=False)
    assert _rows(tmp_path / "c" / "history.csv")[1] != rows
