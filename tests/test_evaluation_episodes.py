"""The evaluation plan, the one aggregation rule and its intervals, on hand-made figures; the batched path of the
rollouts against one run_episode per job."""

from __future__ import annotations

import numpy as np
import pytest

from admitgym.control.params import LimiterParams
from admitgym.evaluation.episodes import (
    Episode,
    bootstrap_mean_ci,
    joint_statistics,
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


def _twins_of(plan: list[Episode]) -> dict[int, float]:
    """The drawn twins of a plan, by index: their friction (one of the twin's unknowns)."""
    return {e.twin: dict(e.overrides)["robot.frictionloss"][0] for e in plan}


def test_heldout_replicates_run_on_distinct_twins_drawn_apart_from_training():
    from admitgym.envs.context import load_env_config

    u = load_env_config(None)["unknowns"]
    assert (u["heldout_twins"], u["heldout_seed"]) == (16, 1) and u["twins"] == 8
    plan = plan_episodes(["contact"], episodes=12, contexts="heldout", seeds=5, seed=2)
    groups: dict[str, list[int]] = {}
    for e in plan:
        groups.setdefault(e.group, []).append(e.twin)
    for i, twins in enumerate(groups.values()):  # context i: default_rng([seed, i]).permutation(16)[:seeds]
        assert twins == list(np.random.default_rng([2, i]).permutation(16)[:5])
        assert len(set(twins)) == 5  # distinct twins per context
    assert max(e.twin for e in plan) >= 8  # beyond the training twins' indices
    held = _twins_of(plan)
    assert len(set(held.values())) == len(held)  # distinct twins, distinct friction
    train = _twins_of(plan_episodes(["contact"], episodes=12, contexts="train", seeds=5, seed=2))
    assert set(train) <= set(range(8)) and not set(held.values()) & set(train.values())  # drawn apart
    extra = _twins_of(plan_episodes(["contact"], episodes=12, contexts="extrapolate", seeds=5, seed=2))
    assert all(held[k] == v for k, v in extra.items() if k in held)  # every held-out set shares the 16 twins
    again = plan_episodes(["contact"], episodes=12, contexts="heldout", seeds=5, seed=2)
    assert again == plan
    assert {e.context_set for e in plan} == {"heldout"} and not any(e.full_grid for e in plan)
    nominal = plan_episodes(["contact"], episodes=2, contexts="heldout", seeds=2, twins=False)
    assert {e.twin for e in nominal} == {None}
    assert Episode("hand", (), 0).twin is None
    with pytest.raises(ValueError, match=r"seeds = 9.*only 8"):
        plan_episodes(["contact"], episodes=1, contexts="train", seeds=9)


def test_a_train_plan_runs_on_the_environments_training_twins():
    from admitgym.envs.context import Context
    from admitgym.envs.limiter_tuning import LimiterTuningEnv

    plan = plan_episodes(["hand"], episodes=3, contexts="train", seeds=4, seed=0)
    env = LimiterTuningEnv(context_set="train", scenarios=["hand"], episode_overrides={})
    for e in plan:
        want = env.twin_overrides(Context(scenario="hand", twin=e.twin))
        assert {k: dict(e.overrides)[k] for k in want} == want
    env.close()


def test_the_whole_grid_is_recorded_in_the_plan():
    assert all(e.full_grid for e in plan_episodes(["hand"], contexts="heldout", seeds=1))
    assert not any(e.full_grid for e in plan_episodes(["hand"], episodes=4, contexts="heldout", seeds=1))
    assert not any(e.full_grid for e in plan_episodes(["hand"], episodes=2))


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


def _fake_map(seen: list[tuple]):
    """A ``map_fn`` for evaluate that runs no rollout: metrics made from the job's parameters (lag grows with
    B, vibration with J), and every job recorded."""
    from admitgym.evaluation.episodes import METRICS

    def run(fn, tasks):
        out = []
        for chunk in tasks:
            res = []
            for i, (_ep, who, params, variant) in chunk:
                seen.append((who, params, variant))
                m = {k: 0 for k in METRICS} | {"response_kind": "lag_error"}
                b, j = float(np.max(params.B)), float(np.max(params.J))
                m |= {
                    "vibration": j / 300.0,
                    "vibration_measured": j / 300.0,
                    "noise_floor": 0.0,
                    "response": b,
                    "lag_error": b,
                    "impact_ratio": 1.0,
                    "settling_s": 0.1,
                    "force_iae_s": 0.1,
                }
                res.append((i, m))
            out.append(res)
        return out

    return run


def _evaluate(params: LimiterParams, seen: list[tuple] | None = None) -> dict:
    from admitgym.evaluation.episodes import evaluate

    plan = [Episode("hand", (), s, group=f"c{s // 2}", context_set="heldout", full_grid=True) for s in range(6)]
    return evaluate(params, plan, progress=False, map_fn=_fake_map([] if seen is None else seen))


def test_the_reference_is_table1s_limiter_on_the_profiles_own_admittance():
    from admitgym.evaluation.episodes import reference_params

    stiff = PAPER.replace(B=2.0, K=16.0)  # M = B^2 / 4K still: a stiffer, more damped admittance
    seen: list[tuple] = []
    res = _evaluate(stiff, seen)["hand"]
    ref = PAPER.replace(B=2.0, K=16.0)
    assert {(who, v) for who, p, v in seen if who != "profile"} == {("paper", "cP"), ("cN", "cN")}
    assert all(p == ref for who, p, _ in seen if who != "profile")
    # same admittance on both sides: the lag cannot be gamed by B (B = 2 against B = 0.5 would be x4)
    assert res["profile"]["intervals"]["lag_error"]["ratio"] == pytest.approx(1.0)
    assert res["paper"]["params"] == ref.to_dict() == res["cN"]["params"]
    assert res["profile"]["full_grid"] and res["paper"]["full_grid"]
    # the limiter alone is Table 1's; per joint, broadcast per joint
    per_joint = PAPER.replace(M=(0.0625, 0.1), B=(0.5, 0.6), J=(400.0, 350.0), Js=(900.0, 800.0))
    r = reference_params(per_joint)
    assert r.M == (0.0625, 0.1) and r.B == (0.5, 0.6) and r.J == 300.0 and r.Js == 500.0
    assert r.arrays(2)["J"].tolist() == [300.0, 300.0]


def test_with_table1s_admittance_the_reference_is_table1_and_the_results_unchanged():
    from admitgym.evaluation.episodes import reference_params

    limiter_only = PAPER.replace(J=400.0, Js=2000.0, Jy=100.0, H=5000.0, P=0.02)
    assert reference_params(PAPER) == PAPER and reference_params(limiter_only) == PAPER
    a, b = _evaluate(limiter_only), _evaluate(limiter_only)
    assert a == b and a["hand"]["paper"]["params"] == PAPER.to_dict()
    assert a["hand"]["profile"]["ratio_vibration"] == pytest.approx(400.0 / 300.0)


def test_table1s_limiter_invalid_on_the_profiles_limits_is_a_config_error():
    from admitgym.errors import ConfigError
    from admitgym.evaluation.episodes import reference_params

    fast = PAPER.replace(A=6.0, J=600.0, Js=900.0)  # valid itself; Table 1's P = 0.015 < 6 / 300 - T = 0.018
    with pytest.raises(ConfigError, match=r"Table 1's limiter is not valid with this profile's A = 6.0: eq. \(32\)"):
        reference_params(fast)


def _mj(vib: list[float], lag: list[float]) -> dict:
    return {**_m(float(np.mean(vib)), float(np.mean(lag))), "vibration_joints": vib, "vibration_measured_joints": vib,
            "lag_error_joints": lag}  # fmt: skip


def test_joint_statistics_apply_the_one_rule_to_each_joint():
    eps = [Episode("circle", (), i, group=f"c{i // 2}") for i in range(8)]  # 4 contexts x 2 replicates
    ref = [_mj([0.2, 0.01], [0.1, 0.1]) for _ in eps]
    # joint 0: half Table 1's vibration everywhere; joint 1: half in two contexts, double in two (ratio 1)
    mine = [_mj([0.1, 0.005 if i < 4 else 0.02], [0.1, 0.11]) for i in range(8)]
    st = joint_statistics(eps, mine, ref, seed=0)
    v0, v1 = st["vibration"]
    assert v0 == {"ratio": pytest.approx(0.5), "ci_low": pytest.approx(0.5), "ci_high": pytest.approx(0.5)}
    assert v1["ratio"] == pytest.approx(1.0) and v1["ci_low"] < 1.0 < v1["ci_high"]
    assert [x["ratio"] for x in st["lag_error"]] == pytest.approx([1.0, 1.1])
    assert set(st) == {"vibration", "vibration_measured", "lag_error"}
    one = [_mj([0.1], [0.1]) for _ in eps]  # one controlled joint: nothing per joint
    assert joint_statistics(eps, one, one) == {}


def test_episodes_on_a_physically_unstable_twin_are_left_out_by_the_references_alone():
    from admitgym.evaluation.episodes import MAX_SATURATED_FRACTION, _leave_out_unstable, left_out_line

    eps = [Episode("circle", (), i, group=f"c{i // 2}", twin=i) for i in range(6)]  # 3 contexts x 2 replicates
    hi, lo = MAX_SATURATED_FRACTION + 0.01, MAX_SATURATED_FRACTION  # "more than" the share: lo is kept

    def rows(sat):
        return [{**_m(1.0, 1.0), "saturated_fraction": x} for x in sat]

    by = {
        "profile": rows([0.9, 0.0, 0.9, 0.0, 0.0, 0.0]),  # the profile saturating never earns a way out
        "paper": rows([0.0, lo, hi, 0.0, hi, lo]),
        "cN": rows([0.0, lo, 0.0, hi, hi, float("nan")]),  # NaN: not a working run either
    }
    kept, kept_eps, rec = _leave_out_unstable(by, eps)
    assert [e.seed for e in kept_eps] == [0, 1]  # a reference above the share, or NaN: episodes 2-5 out
    assert rec["episodes"] == 4 and rec["contexts"] == 2 and rec["twins"] == [2, 3, 4, 5]  # c1, c2 gone whole
    assert rec["capped"] == {"profile": 1, "paper": 2, "cN": 3}  # what each did on the episodes left out
    assert rec["capped_kept"] == {"profile": 1, "paper": 0, "cN": 0}  # the profile's own failure stays counted
    assert [m["saturated_fraction"] for m in kept["profile"]] == [0.9, 0.0]
    assert all(len(v) == 2 for v in kept.values())
    assert "left out: 4 episodes (2 contexts whole)" in left_out_line(rec) and "paper or cN" in left_out_line(rec)
    only_paper = {"profile": by["profile"], "paper": by["paper"]}  # without cN, Table 1 alone decides
    assert _leave_out_unstable(only_paper, eps)[2]["episodes"] == 2
    with pytest.raises(ValueError, match="every circle episode"):
        _leave_out_unstable({w: rows([hi] * 6) for w in ("profile", "paper", "cN")}, eps)


def test_a_fresh_heldout_seed_draws_other_twins_and_never_the_training_ones():
    plan = plan_episodes(["contact"], episodes=12, contexts="heldout", seeds=5, seed=2)
    fresh = plan_episodes(["contact"], episodes=12, contexts="heldout", seeds=5, seed=2, heldout_seed=2)
    assert [e.twin for e in fresh] == [e.twin for e in plan]  # the same plan of indices ...
    held, new = _twins_of(plan), _twins_of(fresh)
    assert not set(held.values()) & set(new.values())  # ... on other twins
    train = _twins_of(plan_episodes(["contact"], episodes=12, contexts="train", seeds=5, seed=2))
    assert not set(new.values()) & set(train.values())
    with pytest.raises(ValueError, match="training twins' seed"):
        plan_episodes(["contact"], episodes=1, contexts="heldout", heldout_seed=0)
