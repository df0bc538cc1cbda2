"""Random search as a local search around Table 1 with common random numbers."""

from __future__ import annotations

import copy
import csv

import numpy as np
import pytest

import agents
from admitgym.errors import ConfigError

LOCAL = {
    "seed": 2,
    "episodes": 12,
    "n_envs": 1,
    "env": {
        "scenarios": ["contact", "hand"],
        "episode_overrides": {"contact": {"duration": 1.8}, "hand": {"duration": 3.0}},
    },
    "random": {"repeats": 3, "center": "table1", "radius": 0.1, "common": True},
}


def test_local_search_scores_every_candidate_on_the_same_contexts_near_table1(tmp_path):
    best = agents.tune("random", LOCAL, tmp_path, progress=False)
    rows = list(csv.DictReader((tmp_path / "history.csv").open()))
    assert len(rows) == 12
    keys = ("scenario", "dead_time", "bandwidth_hz", "pole_stiffness", "payload")
    groups = [rows[i : i + 3] for i in range(0, 12, 3)]
    first = [tuple(r[k] for k in keys) for r in groups[0]]
    for g in groups:
        assert [tuple(r[k] for k in keys) for r in g] == first  # common contexts
        assert len({r["J"] for r in g}) == 1  # one candidate per group
    assert float(groups[0][0]["J"]) == pytest.approx(300.0, rel=1e-6)  # candidate 0 is Table 1
    J = np.array([float(g[0]["J"]) for g in groups[1:]])
    assert (J < 450).all()  # radius 0.1 in the log-scale action stays near Table 1's J = 300
    means = [np.mean([float(r["reward"]) for r in g]) for g in groups]
    assert best["reward"] == pytest.approx(max(means))
    assert "same contexts" in best["selection"]


@pytest.mark.parametrize(("key", "value"), [("center", "middle"), ("radius", -1.0), ("common", "yes")])
def test_bad_local_search_settings_name_the_key(tmp_path, key, value):
    cfg = copy.deepcopy(LOCAL)
    cfg["random"][key] = value
    with pytest.raises(ConfigError, match=f"random.{key}"):
        agents.tune("random", cfg, tmp_path, progress=False)
