"""The one selection rule, and every simulated episode counted in the budget, for all five tuners."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import agents
from admitgym.control.params import LimiterParams
from agents.env_factory import make_env, table1_action
from agents.selection import Candidate, reserve, select, selection_contexts

FAST = {
    "seed": 1,
    "n_envs": 1,
    "checkpoint_every": 8,
    "env": {
        "scenarios": ["contact", "hand"],
        "episode_overrides": {"contact": {"duration": 1.6}, "hand": {"duration": 2.6}},
    },
    "selection": {"top": 2, "contexts": 2},
    "cmaes": {"popsize": 3, "repeats": 2},
    "random": {"repeats": 2},
    "optuna": {"contexts": 2, "batch": 2, "population": 4},
    "ppo": {"n_steps": 8, "batch_size": 8, "n_epochs": 1},
    "sac": {"learning_starts": 4, "batch_size": 8},
}


@pytest.fixture
def count_rollouts(monkeypatch):
    """Counts the rollouts of admitgym.sim.rollout.run_scenario and admitgym.sim.batch.run_batch (every
    simulated episode goes through one of them)."""
    import admitgym.sim.batch as batch
    import admitgym.sim.rollout as rollout

    calls = {"n": 0}
    real, real_batch = rollout.run_scenario, batch.run_batch

    def counted(*a, **k):
        calls["n"] += 1
        return real(*a, **k)

    def counted_batch(scenarios, *a, **k):
        out = real_batch(scenarios, *a, **k)
        calls["n"] += len(out)
        return out

    monkeypatch.setattr(rollout, "run_scenario", counted)
    monkeypatch.setattr(batch, "run_batch", counted_batch)
    return calls


@pytest.mark.parametrize("method", ["random", "cmaes", "optuna", "ppo", "sac"])
def test_every_simulated_episode_is_counted_and_within_the_budget(tmp_path, count_rollouts, method):
    budget = 30
    best = agents.tune(method, FAST, tmp_path, episodes=budget, progress=False)
    b = best["budget"]
    assert b["total"] == count_rollouts["n"]  # references, search and selection episodes, all of them
    assert b["total"] <= budget == b["limit"]
    assert b["selection"] == reserve(agents.load_config(FAST)) == 2 * (2 + 1)
    assert b["references"] >= 1
    with (tmp_path / "selection.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * len(best["selection_scores"])
    # the chosen candidate is the best mean reward on the common selection contexts
    assert best["reward"] == pytest.approx(max(s["reward"] for s in best["selection_scores"]))
    assert json.loads((tmp_path / "best.json").read_text())["budget"] == b


def test_selection_re_scores_the_top_candidates_on_common_contexts(tmp_path):
    cfg = agents.load_config(FAST)
    ctxs = selection_contexts(cfg, 3)
    assert [c.scenario for c in ctxs] == ["contact", "hand"]
    assert [c.key() for c in selection_contexts(cfg, 3)] == [c.key() for c in ctxs]  # the same for every tuner
    paper = LimiterParams.paper()
    cands = [
        Candidate("table 1", 0.5, params=paper),
        Candidate("low estimate", -9.0, params=paper.replace(J=2000.0, Js=4000.0)),
        Candidate("soft", 0.1, params=paper.replace(Jy=150.0)),
    ]
    sel = select(cfg, cands, 3, tmp_path)
    assert [s["label"] for s in sel["scores"]] == ["table 1", "soft"]  # top 2 by estimate only
    assert sel["episodes"] == 2 * 3  # Table 1 once per context + 2 candidates
    t1 = sel["scores"][0]
    assert t1["vibration_ratio"] == pytest.approx(1.0) and t1["reward"] == pytest.approx(sel["table1_reward"])
    assert sel["reward"] == max(s["reward"] for s in sel["scores"])


def test_a_policy_candidate_acts_per_context(tmp_path):
    cfg = agents.load_config(FAST)
    paper = LimiterParams.paper()
    seen = []

    def policy(ctx):
        seen.append(ctx.scenario)
        return paper

    sel = select(cfg, [Candidate("policy", 0.0, policy=policy)], 0, tmp_path)
    assert seen == ["contact", "hand"] and sel["vibration_ratio"] == pytest.approx(1.0)


def test_cmaes_starts_exactly_at_table1_and_ranks_a_generation_on_common_contexts(tmp_path):
    best = agents.tune("cmaes", FAST, tmp_path, episodes=30, progress=False)
    assert np.allclose(best["x0"], table1_action("wide"))
    from admitgym.envs.space import WideMap

    p = WideMap().to_params(np.array(best["x0"]), LimiterParams.paper())
    assert (p.J, p.Js, p.Jy, p.H) == pytest.approx((300.0, 500.0, 30.0, 3000.0))
    with (tmp_path / "history.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    keys = ("scenario", "dead_time", "bandwidth_hz", "pole_stiffness", "payload")
    gen = rows[: 3 * 2]  # popsize 3 x repeats 2
    per_cand = [tuple(tuple(r[k] for k in keys) for r in gen[i : i + 2]) for i in range(0, 6, 2)]
    assert len(set(per_cand)) == 1  # every candidate on the same two contexts


def test_the_episode_pool_on_the_batched_twin_equals_one_rollout_per_job():
    """Bit for bit, in this process and over 2 workers: jobs sharing a context share a twin there."""
    from agents.selection import EpisodePool, _episode, pinned_contexts

    cfg = agents.load_config(FAST)
    env = make_env(cfg)
    ctxs = pinned_contexts(cfg, 3, 7, 0)
    ovs = [env.overrides_for(c) for c in ctxs]
    env.close()
    fast = LimiterParams.paper().replace(J=900.0, Js=1800.0, Jy=60.0, H=400.0)
    jobs = [(c, o, p) for p in (LimiterParams.paper(), fast) for c, o in zip(ctxs, ovs)]
    want = [_episode(j) for j in jobs]
    for workers in (1, 2):
        with EpisodePool(workers) as pool:
            got = pool.map(jobs)
        for g, w in zip(got, want):
            assert set(g) == set(w)
            for k in w:
                assert g[k] == w[k] or (isinstance(w[k], float) and np.isnan(w[k]) and np.isnan(g[k])), k
