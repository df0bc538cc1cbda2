"""The evaluation plan, the one aggregation rule and its intervals, on hand-made figures; the batched path of the
rollouts against one run_episode per job."""

from __future__ import annotations

import numpy as np
import pytest

from admitgym.control.params import LimiterParams
from agents.evaluation import (
    Episode,
    bootstrap_mean_ci,
    paired_statistics,
    plan_chunks,
    plan_episodes,
    run_episode,
    run_jobs,
)


def _m(v: float, resp: float, losses: int = 0, viol: int = 0) -> dict:
    return {"vibration": v, "vibration_measured": v, "response": resp, "response_kind": "lag_error",
            "impact_ratio": 1.0, "settling_s": 0.0, "force_iae_s": 0.0, "lag_error": resp, "contact_losses": losses,
            "violations": viol}  # fmt: skip


def test_heldout_plan_is_the_whole_grid_times_the_replicates_on_distinct_twins_and_seeds():
    plan = plan_episodes(["contact", "hand"], contexts="heldout", seeds=3)
    contact = [e for e in plan if e.scenario == "contact"]
    hand = [e for e in plan if e.scenario == "hand"]
    assert len(contact) == 4 * 4 * 4 * 2 * 3  # dead times x PD frequencies x stiffnesses x payloads x seeds
    assert len(hand) == 4 * 4 * 2 * 3  # no pole: its stiffness is not a context of the hand
    assert len({e.group for e in contact}) == 128
    first = [e for e in contact if e.group == contact[0].group]
    assert len({e.seed for e in first}) == 3
    assert len({dict(e.overrides)["robot.frictionloss"][0] for e in first}) == 3  # three drawn twins
    drawn = plan_episodes(["contact"], episodes=5, contexts="heldout", seeds=1, seed=1)
    assert len({e.group for e in drawn}) == 5
    with pytest.raises(ValueError, match="only 128"):
        plan_episodes(["contact"], episodes=500, contexts="heldout")


def test_replicates_rotate_over_every_drawn_twin_with_balanced_counts():
    from collections import Counter

    from admitgym.envs.context import load_env_config

    n = load_env_config(None)["unknowns"]["twins"]
    plan = plan_episodes(["contact"], episodes=12, contexts="heldout", seeds=5, seed=2)
    counts = Counter(e.twin for e in plan)
    assert set(counts) == set(range(n))  # replicate r mod n alone would never run twins 5..n-1 with 5 seeds
    assert max(counts.values()) - min(counts.values()) <= 1
    groups: dict[str, list[int]] = {}
    for e in plan:
        groups.setdefault(e.group, []).append(e.twin)
    firsts = [g[0] for g in groups.values()]
    assert firsts[:3] == [0, 5 % n, 10 % n]  # context i starts at twin i * seeds mod n
    # the twin's unknowns are in the episode's overrides: distinct twins, distinct friction
    by_twin = {e.twin: dict(e.overrides)["robot.frictionloss"][0] for e in plan}
    assert len(set(by_twin.values())) == n
    again = plan_episodes(["contact"], episodes=12, contexts="heldout", seeds=5, seed=2)
    assert again == plan
    assert {e.context_set for e in plan} == {"heldout"}
    nominal = plan_episodes(["contact"], episodes=2, contexts="heldout", seeds=2, twins=False)
    assert {e.twin for e in nominal} == {None}
    assert Episode("hand", (), 0).twin is None


def test_paired_statistics_is_the_geometric_mean_over_contexts_with_a_bootstrap_interval():
    eps = [Episode("hand", (), i, group=f"c{i // 2}") for i in range(8)]  # 4 contexts x 2 replicates
    ref = [_m(1.0, 1.0) for _ in eps]
    mine = [_m(0.5 if i < 4 else 2.0, 1.0, losses=int(i == 7), viol=3 * int(i == 0)) for i in range(8)]
    st = paired_statistics(eps, mine, ref, seed=0)
    assert st["vibration"]["ratio"] == pytest.approx(1.0)  # exp(mean(ln 0.5, ln 0.5, ln 2, ln 2))
    assert st["vibration"]["ci_low"] < 1.0 < st["vibration"]["ci_high"]
    assert st["response"] == {"ratio": 1.0, "ci_low": 1.0, "ci_high": 1.0}
    assert st["contact_losses"]["diff"] == 1 and st["violations"]["diff"] == 3
    same = paired_statistics(eps, [_m(0.5, 1.0)] * 8, ref, seed=0)["vibration"]
    assert same == {"ratio": pytest.approx(0.5), "ci_low": pytest.approx(0.5), "ci_high": pytest.approx(0.5)}


def test_bootstrap_interval_is_seeded_and_covers_the_mean():
    x = np.random.default_rng(3).normal(1.0, 0.2, 40)
    a, b = bootstrap_mean_ci(x, seed=5), bootstrap_mean_ci(x, seed=5)
    assert a == b and a[0] < x.mean() < a[1]
    assert np.isnan(bootstrap_mean_ci(np.array([1.0]))[0])


PAPER = LimiterParams.paper()
SPEC = {"profile": (PAPER.replace(J=400.0, Js=2000.0, Jy=100.0), "cP"), "paper": (PAPER, "cP"), "cN": (PAPER, "cN")}


def _jobs(plan: list[Episode]) -> list[tuple]:
    return [(ep, who, *SPEC[who]) for ep in plan for who in SPEC]


def _assert_same_metrics(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k, va in a.items():
        vb = b[k]
        assert type(va) is type(vb), k
        assert va == vb or (va != va and vb != vb), (k, va, vb)  # equal, or both NaN


@pytest.fixture(scope="module")
def small_plan() -> tuple[list[tuple], list[dict]]:
    """3 held-out contexts x 2 replicates x 3 controllers of contact and of hand, and run_episode of each job."""
    plan = plan_episodes(["contact", "hand"], episodes=3, contexts="heldout", seeds=2, seed=1)
    jobs = _jobs(plan)
    return jobs, [run_episode(ep, params, variant) for ep, _, params, variant in jobs]


def test_the_batched_path_gives_run_episodes_metrics_bit_for_bit_in_the_jobs_order(small_plan):
    jobs, ref = small_plan
    assert len(jobs) == 36
    for workers in (1, 2):
        got = run_jobs(jobs, workers=workers)
        assert len(got) == len(ref)
        for a, b in zip(ref, got):
            _assert_same_metrics(a, b)
    assert ref[0]["vibration"] != ref[1]["vibration"] != ref[2]["vibration"]  # the controllers differ


def test_a_map_fn_runs_one_task_per_chunk_with_the_same_metrics(small_plan):
    jobs, ref = small_plan
    tasks: list[int] = []

    def map_fn(fn, items):  # as admitgym.distributed.ray_map: fn over picklable items, results in order
        items = list(items)
        tasks.append(len(items))
        return [fn(x) for x in items]

    got = run_jobs(jobs, workers=2, map_fn=map_fn)
    assert tasks == [len(plan_chunks(jobs, 2))] and tasks[0] >= 2
    for a, b in zip(ref, got):
        _assert_same_metrics(a, b)
    per_job = run_jobs(jobs[:2], map_fn=map_fn, batch=False)
    assert tasks[-1] == 2
    for a, b in zip(ref[:2], per_job):
        _assert_same_metrics(a, b)


def test_chunks_hold_whole_episodes_of_one_scenario_and_every_job_once():
    plan = plan_episodes(["contact", "hand"], episodes=5, contexts="heldout", seeds=3, seed=4)
    plan += plan_episodes(["circle"], episodes=4, seed=9)  # the default context: one overrides, four seeds
    jobs = _jobs(plan)
    for workers, max_batch in ((1, 16), (2, 16), (2, 4), (7, 16), (1, 1)):
        chunks = plan_chunks(jobs, workers, max_batch)
        idx = sorted(i for c in chunks for i, _ in c)
        assert idx == list(range(len(jobs)))
        for c in chunks:
            assert len({job[0].scenario for _, job in c}) == 1
            episodes = {(repr(job[0].overrides), job[0].seed) for _, job in c}
            assert len(episodes) <= max_batch
            assert len(c) == 3 * len(episodes)  # every controller of an episode in the episode's chunk
            assert [i for i, _ in c] == sorted(i for i, _ in c)
        assert len(chunks) >= min(workers, len(plan))
        sizes = {}
        for c in chunks:
            sizes.setdefault(c[0][1][0].scenario, []).append(len(c))
        assert all(max(s) - min(s) <= 3 for s in sizes.values())  # near-equal: within one episode
    assert len(plan_chunks(jobs, 1, 16)) == 3  # contact's 15 episodes, hand's 15, circle's 4: one chunk each
    assert len(plan_chunks(jobs, 2, 4)) == 4 + 4 + 1  # 15 episodes in chunks of at most 4: four chunks
    with pytest.raises(ValueError, match="max_batch"):
        plan_chunks(jobs, 1, 0)
