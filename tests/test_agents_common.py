"""Training config validation, the run directory files and the black-box tuners on tiny budgets."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest

import agents
from admitgym.errors import ConfigError
from agents.common import HISTORY_COLUMNS, config_hash, load_config, truncate_history, validate_config

TINY = {
    "episodes": 30,
    "n_envs": 1,
    "checkpoint_every": 8,
    "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
    "cmaes": {"popsize": 4, "sigma0": 0.4, "repeats": 1},
    "selection": {"top": 2, "contexts": 2},
}


def _rows(path):
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        return reader.fieldnames, list(reader)


def test_defaults_are_filled_and_the_shipped_configs_validate():
    cfg = validate_config({"episodes": 5})
    assert cfg["episodes"] == 5 and cfg["algo"] == "ppo" and cfg["ppo"]["gamma"] == 0.0
    for name in ("quick", "full"):
        c = load_config(f"configs/train/{name}.yaml")
        assert c["n_envs"] == 2 and c["episodes"] >= 600
    shipped = sorted(Path("configs/train").glob("*.yaml"))
    assert len(shipped) >= 6
    for path in shipped:  # every shipped training config loads (compare.yaml is a comparison's own schema)
        if path.name != "compare.yaml":
            load_config(path)
    two = load_config("configs/train/two-mode.yaml")
    assert two["optuna"]["schedule"] == "two_mode" and two["optuna"]["response_bound"] == 1.0
    assert config_hash(cfg) == config_hash(json.loads(json.dumps(cfg)))
    assert config_hash(cfg) != config_hash({**cfg, "seed": 1})


@pytest.mark.parametrize(
    "data, key",
    [
        ({"episodez": 3}, "episodez"),
        ({"ppo": {"n_step": 3}}, "ppo.n_step"),
        ({"env": {"weights": {"vib": 1.0}}}, "env.weights.vib"),
        ({"episodes": 0}, "episodes"),
        ({"algo": "dqn"}, "algo"),
        ({"cmaes": {"popsize": 1}}, "cmaes.popsize"),
        ({"vector": "ray"}, "vector"),
    ],
)
def test_bad_config_names_the_key(data, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        validate_config(data)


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


def test_truncate_history_keeps_the_first_episodes(tmp_path):
    agents.tune("random", {**TINY, "episodes": 16}, tmp_path, progress=False)
    assert truncate_history(tmp_path / "history.csv", 4) == 4
    assert [int(r["episode"]) for r in _rows(tmp_path / "history.csv")[1]] == [1, 2, 3, 4]


def test_random_search_on_two_parallel_envs_is_seeded_and_sees_the_ppo_contexts(tmp_path):
    cfg = {**TINY, "episodes": 30, "n_envs": 2, "random": {"repeats": 2}}
    for name in ("a", "b"):
        agents.tune("random", cfg, tmp_path / name, seed=9, progress=False)
    a, b = (_rows(tmp_path / n / "history.csv")[1] for n in ("a", "b"))
    best = json.loads((tmp_path / "a" / "best.json").read_text())
    assert a == b and [int(r["episode"]) for r in a] == list(range(1, best["budget"]["search"] + 1))
    assert len(a) >= 4 and a[0]["J"] == a[1]["J"] and a[2]["J"] == a[3]["J"] != a[0]["J"]  # 2 episodes each
    assert best["budget"]["total"] <= 30
