"""run.json (started, finished, wall time, resumed runs) and best.json (an action of the space, clipped)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from admitgym.configio import config_hash
from admitgym.control.params import LimiterParams
from agents.env_factory import table1_action
from agents.run_files import RunRecord, write_best
from agents.train_config import validate_config


def test_run_json_is_written_at_the_start_and_finished_at_the_end(tmp_path):
    cfg = validate_config({"episodes": 7, "seed": 3})
    record = RunRecord(tmp_path, "cmaes", cfg, 3, 7)
    start = json.loads((tmp_path / "run.json").read_text())
    assert start["finished"] is None and start["wall_s"] is None and start["started"].endswith("+00:00")
    assert start["method"] == "cmaes" and start["seed"] == 3 and start["episodes"] == 7
    assert start["config_hash"] == config_hash(cfg) and start["code_version"]
    assert "calibration" not in start
    done = record.finish()
    assert json.loads((tmp_path / "run.json").read_text()) == done
    assert done["finished"] >= done["started"] and 0.0 <= done["wall_s"] < 60.0


def test_a_resumed_run_adds_the_previous_wall_time_of_the_same_method(tmp_path):
    cfg = validate_config({})
    (tmp_path / "run.json").write_text(json.dumps({"method": "ppo", "wall_s": 100.0}))
    assert RunRecord(tmp_path, "ppo", cfg, 0, 1).finish(resumed=True)["wall_s"] >= 100.0
    (tmp_path / "run.json").write_text(json.dumps({"method": "ppo", "wall_s": 100.0}))
    assert RunRecord(tmp_path, "ppo", cfg, 0, 1).finish(resumed=False)["wall_s"] < 100.0
    (tmp_path / "run.json").write_text(json.dumps({"method": "sac", "wall_s": 100.0}))
    assert RunRecord(tmp_path, "ppo", cfg, 0, 1).finish(resumed=True)["wall_s"] < 100.0
    (tmp_path / "run.json").write_text("{not json")
    assert RunRecord(tmp_path, "ppo", cfg, 0, 1).finish(resumed=True)["wall_s"] < 100.0


def test_best_json_holds_the_params_of_the_clipped_action(tmp_path):
    best = write_best(tmp_path, "random", table1_action("wide"), 0.25, space="wide", n_episodes=2)
    assert json.loads((tmp_path / "best.json").read_text()) == best
    assert best["method"] == "random" and best["reward"] == 0.25 and best["n_episodes"] == 2
    assert best["action_space"] == "wide" and best["params"] == pytest.approx(LimiterParams.paper().to_dict())
    clipped = write_best(tmp_path, "cmaes", [3.0, -2.0, 0.0, 0.5], np.float64(-1.0))
    assert clipped["action"] == [1.0, -1.0, 0.0, 0.5] and isinstance(clipped["reward"], float)
