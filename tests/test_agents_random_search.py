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
    "episodes": 30,
    "n_envs": 1,
    "env": {
        "scenarios": ["contact", "hand"],
        "episode_overrides": {"contact": {"duration": 1.8}, "hand": {"duration": 3.0}},
    },
    "random": {"repeats": 3, "center": "table1", "radius": 0.1, "common": True},
    "selection": {"top": 2, "contexts": 2},
}


def test_local_search_scores_every_candidate_on_the_same_contexts_near_table1(tmp_path):
    best = agents.tune("random", LOCAL, tmp_path, progress=False)
    rows = list(csv.DictReader((tmp_path / "history.csv").open()))
    assert len(rows) == best["budget"]["search"] and len(rows) % 3 == 0 and len(rows) >= 9
    assert best["budget"]["references"] == 3  # the three common contexts, each run once for Table 1
    keys = ("scenario", "dead_time", "bandwidth_hz", "pole_stiffness", "payload")
    groups = [rows[i : i + 3] for i in range(0, len(rows), 3)]
    first = [tuple(r[k] for k in keys) for r in groups[0]]
    for g in groups:
        assert [tuple(r[k] for k in keys) for r in g] == first  # common contexts
        assert len({r["J"] for r in g}) == 1  # one candidate per group
    assert float(groups[0][0]["J"]) == pytest.approx(300.0, rel=1e-6)  # candidate 0 is Table 1, exactly
    J = np.array([float(g[0]["J"]) for g in groups[1:]])
    # radius 0.1 in x is 0.05 in u; J = 100 * 60^u, so 3 sd above Table 1 is 300 * 60^0.15 = 554
    assert (J < 554).all()
    means = sorted((np.mean([float(r["reward"]) for r in g]) for g in groups), reverse=True)
    # not the best of noisy means: the top 2 by their mean are re-scored on the common selection contexts
    assert sorted(s["estimate"] for s in best["selection_scores"]) == pytest.approx(sorted(means[:2]))
    assert best["reward"] == pytest.approx(max(s["reward"] for s in best["selection_scores"]))
    assert "common training contexts" in best["selection"]


@pytest.mark.parametrize(("key", "value"), [("center", "middle"), ("radius", -1.0), ("common", "yes")])
def test_bad_local_search_settings_name_the_key(tmp_path, key, value):
    cfg = copy.deepcopy(LOCAL)
    cfg["random"][key] = value
    with pytest.raises(ConfigError, match=f"random.{key}"):
        agents.tune("random", cfg, tmp_path, progress=False)
