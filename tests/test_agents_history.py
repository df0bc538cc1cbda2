"""history.csv: one row per episode from the step info, written as the run goes, read back, truncated."""

from __future__ import annotations

import numpy as np
import pytest
from tiny_runs import TINY
from tiny_runs import csv_rows as _rows

import agents
from agents.history import HISTORY_COLUMNS, HistoryWriter, history_row, read_history, truncate_history


def _info(reward: float) -> dict:
    """A step info as the environment returns it (per-joint limiter parameters: joint 0's go in the row)."""
    return {
        "reward": reward,
        "vibration_ratio": 0.8,
        "responsiveness_ratio": 1.05,
        "metrics": {"contact_losses": 1, "violations": 0},
        "params": {"J": np.array([250.0, 1.0]), "Js": 900.0, "Jy": 40.0, "H": 0.02},
        "context": {
            "scenario": "contact",
            "dead_time": 0.012,
            "bandwidth_hz": 12.5,
            "stiffness_class": "soft",
            "pole_stiffness": 3000.0,
            "payload": 0.5,
        },
    }


def test_rows_are_written_flushed_and_read_back_with_their_types(tmp_path):
    path = tmp_path / "history.csv"
    w = HistoryWriter(path)
    w.write(history_row(1, _info(-0.25)))
    assert len(read_history(path)) == 1  # flushed: readable while the run goes on
    w.write(history_row(2, _info(0.5)))
    w.close()
    assert w.count == 2 and tuple(_rows(path)[0]) == HISTORY_COLUMNS
    rows = read_history(path)
    assert [r["episode"] for r in rows] == [1, 2] and [r["reward"] for r in rows] == [-0.25, 0.5]
    assert rows[0]["J"] == 250.0 and rows[0]["Js"] == 900.0 and rows[0]["contact_losses"] == 1
    assert rows[0]["scenario"] == "contact" and rows[0]["stiffness_class"] == "soft" and rows[0]["payload"] == 0.5
    # appending continues the file without a second header
    w = HistoryWriter(path, append=True)
    w.write(history_row(3, _info(1.0)))
    w.close()
    assert [r["episode"] for r in read_history(path)] == [1, 2, 3]


def test_truncate_history_keeps_the_first_episodes(tmp_path):
    agents.tune("random", {**TINY, "episodes": 16}, tmp_path, progress=False)
    assert truncate_history(tmp_path / "history.csv", 4) == 4
    assert [int(r["episode"]) for r in _rows(tmp_path / "history.csv")[1]] == [1, 2, 3, 4]
    assert truncate_history(tmp_path / "missing.csv", 4) == 0


def test_a_row_needs_every_column():
    info = _info(0.0)
    del info["context"]["payload"]
    with pytest.raises(KeyError, match="payload"):
        history_row(1, info)
