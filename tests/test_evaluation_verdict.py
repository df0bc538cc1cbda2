"""The tuned-or-not rule (admitgym/evaluation/verdict.py) on hand-made evaluation results."""

from __future__ import annotations

import pytest

from admitgym.evaluation.verdict import (
    MIN_CONTEXTS,
    MIN_REPLICATES,
    NONINFERIORITY_MARGIN,
    declared_use,
    resolve_use,
    summary_lines,
    verdict,
)


def _results(
    v=(0.8, 0.7, 0.9), r=(1.0, 0.95, 1.08), losses=0, viol=0, scen=("contact", "hand"), contexts=24, reps=5,
    cset="heldout", impact=(1.0, 0.9, 1.05), full_grid=True,
):  # fmt: skip
    iv = {
        "vibration": dict(zip(("ratio", "ci_low", "ci_high"), v)),
        "response": dict(zip(("ratio", "ci_low", "ci_high"), r)),
        "impact_ratio": dict(zip(("ratio", "ci_low", "ci_high"), impact)),
        "contact_losses": {"diff": losses, "ci_low": 0, "ci_high": losses},
        "violations": {"diff": viol, "ci_low": 0, "ci_high": viol},
    }
    row = {"intervals": iv, "response_kind": "lag_error", "contexts": contexts, "episodes": contexts * reps,
           "replicates": reps}  # fmt: skip
    if full_grid is not None:
        row["full_grid"] = full_grid
    if cset is not None:
        row["contexts_set"] = cset
    return {s: {"profile": dict(row)} for s in scen}


def test_a_profile_better_on_every_count_is_tuned():
    v = verdict(_results(), "mixed")
    assert v["tuned"] and v["line"].startswith("TUNED")


@pytest.mark.parametrize(
    ("kw", "failing"),
    [
        ({"v": (0.9, 0.8, 1.01)}, "vibration ratio CI high < 1"),  # less vibration, but inside the noise
        ({"r": (1.3, 1.1, 1.5)}, "CI high <= 1.10"),  # slower beyond the noise
        ({"losses": 1}, "extra contact losses"),
        ({"viol": 4}, "extra violations"),
        ({"contexts": MIN_CONTEXTS - 1}, "not enough evidence"),
        ({"reps": MIN_REPLICATES - 1}, "not enough evidence"),
        ({"cset": "train"}, "not evaluated on held-out contexts"),
        ({"cset": None}, "not evaluated on held-out contexts"),
        ({"impact": (1.2, 1.05, 1.3)}, "impact_ratio ratio CI high <= 1.10"),  # harder impacts beyond the margin
        ({"full_grid": False}, "not the whole held-out grid"),  # a draw of the grid's contexts
        ({"full_grid": None}, "not the whole held-out grid"),  # results that do not record it
    ],
)
def test_each_failed_condition_means_not_tuned_and_the_line_says_deploy_table1(kw, failing):
    v = verdict(_results(**kw), "mixed")
    assert not v["tuned"]
    assert v["line"].startswith("NOT TUNED") and failing in v["line"] and "paper-table1.yaml" in v["line"]


def test_the_line_only_says_held_out_when_it_was():
    assert "(mixed) on held-out contexts" not in verdict(_results(cset="train"), "mixed")["line"]
    assert "(mixed) on held-out contexts" in verdict(_results(losses=2), "mixed")["line"]


def test_the_evidence_thresholds_are_inclusive():
    assert verdict(_results(contexts=MIN_CONTEXTS, reps=MIN_REPLICATES), "mixed")["tuned"]
    # without a replicates field, episodes / contexts is used
    res = _results(contexts=MIN_CONTEXTS, reps=MIN_REPLICATES - 1)
    for s in res:
        res[s]["profile"].pop("replicates")
    assert not verdict(res, "mixed")["tuned"]


@pytest.mark.parametrize(
    ("r", "tuned"),
    [
        (
            (1.02, 0.97, 1.12),
            False,
        ),  # the interval reaches 12 % worse: not shown non-inferior (a low <= 1 rule passed it)
        ((1.06, 1.02, 1.09), True),  # surely a little slower, but within the 10 % margin (a low <= 1 rule failed it)
        ((1.05, 1.0, 1.0 + NONINFERIORITY_MARGIN), True),  # on the margin
    ],
)
def test_responsiveness_is_a_non_inferiority_check_with_a_10_percent_margin(r, tuned):
    assert NONINFERIORITY_MARGIN == pytest.approx(0.10)
    assert verdict(_results(r=r), "mixed")["tuned"] is tuned


def test_declared_use_and_missing_scenarios():
    assert declared_use(["contact"]) == "contact" and declared_use(["hand", "contact"]) == "mixed"
    assert verdict(_results(scen=("contact",)), "contact")["tuned"]
    with pytest.raises(ValueError, match="hand"):
        verdict(_results(scen=("contact",)), "mixed")
    with pytest.raises(ValueError, match="declared use"):
        verdict(_results(), "walking")


def test_a_use_may_be_widened_but_never_narrowed():
    assert resolve_use("contact") == "contact"
    assert resolve_use("contact", "mixed") == "mixed" and resolve_use("hand", "mixed") == "mixed"
    assert resolve_use("mixed", "mixed") == "mixed"
    with pytest.raises(ValueError, match="narrow the profile's declared use mixed"):
        resolve_use("mixed", "contact")
    with pytest.raises(ValueError, match="--use contact"):
        resolve_use("hand", "contact")
    with pytest.raises(ValueError, match="declared use must be one of"):
        resolve_use("contact", "walking")


def test_the_impact_ratio_counts_on_contact_only_and_its_margin_is_inclusive():
    worse = (1.2, 1.05, 1.3)
    assert verdict(_results(impact=worse, scen=("hand",)), "hand")["tuned"]
    assert not verdict(_results(impact=worse, scen=("contact",)), "contact")["tuned"]
    assert verdict(_results(impact=(1.05, 1.0, 1.0 + NONINFERIORITY_MARGIN)), "mixed")["tuned"]


def test_the_summary_shows_every_scenario_of_the_results_the_declared_use_first():
    res = _results(scen=("hand", "contact"))
    lines = summary_lines(res, "contact")
    assert len(lines) == 2
    assert lines[0].startswith("  contact: ") and "impact x1.000" in lines[0]
    assert lines[1].startswith("  hand (not in the declared use: not judged): ") and "impact" not in lines[1]
    assert [ln.split(":")[0].strip() for ln in summary_lines(res, "mixed")] == ["contact", "hand"]


def _scheduled(dead_zones: dict[str, list[float]]) -> dict:
    res = _results()
    for s, f in dead_zones.items():
        res[s]["profile"].update(scheduled=True, dead_zone=f)
    return res


def test_a_schedule_counts_only_at_its_own_dead_zone():
    # the paper's scenarios: contact at 6 Nm, hand at 28 Nm; a schedule's levels are on |f| after F
    res = _scheduled({"contact": [6.0], "hand": [28.0]})
    v = verdict(res, "mixed", dead_zone=(6.0,))
    assert (
        not v["tuned"]
        and "hand: the schedule's levels were evaluated after the scenario's dead zone F = [28.0]" in v["line"]
    )
    assert "contact: the schedule" not in v["line"]  # evaluated at its own 6 Nm there
    assert verdict(_scheduled({"contact": [6.0], "hand": [6.0]}), "mixed", dead_zone=(6.0,))["tuned"]
    assert verdict(res, "mixed")["tuned"]  # no dead zone given: the rule cannot be applied
    one_set = _results()
    for s in one_set:
        one_set[s]["profile"].update(scheduled=False, dead_zone=[28.0])
    assert verdict(one_set, "mixed", dead_zone=(6.0,))["tuned"]  # one set: no levels to misjudge
    six = _scheduled({"contact": [6.0] * 6, "hand": [6.0] * 6})
    assert verdict(six, "mixed", dead_zone=(6.0,))["tuned"]  # a one-joint profile broadcast to six joints


def _circle(joint_vib, joint_lag):
    res = _results(scen=("circle",))
    res["circle"]["profile"]["intervals_joints"] = {
        "vibration": [dict(zip(("ratio", "ci_low", "ci_high"), x)) for x in joint_vib],
        "vibration_measured": [{"ratio": 5.0, "ci_low": 4.0, "ci_high": 6.0}] * len(joint_vib),  # not judged
        "lag_error": [dict(zip(("ratio", "ci_low", "ci_high"), x)) for x in joint_lag],
    }
    return res


def test_a_six_joint_profile_is_judged_on_every_joint_within_the_margin():
    ok = [*[(0.8, 0.7, 0.9)] * 5, (1.05, 1.0, 1.10)]  # the last joint no better, but within the 10 % margin
    v = verdict(_circle(ok, ok), "circle")
    assert v["tuned"], v["line"]
    assert sum("joint" in c["check"] for c in v["checks"]) == 12  # 6 vibration + 6 lag, the measured not judged
    worse = [*ok[:5], (1.12, 1.05, 1.2)]  # a wrist worse beyond the margin, however good the mean
    for vib, lag, name in ((worse, ok, "joint 5 vibration"), (ok, worse, "joint 5 lag_error")):
        v = verdict(_circle(vib, lag), "circle")
        assert not v["tuned"] and name in v["line"], v["line"]
    lines = summary_lines(_circle(ok, ok), "circle")
    assert any(line.strip().startswith("lag_error per joint: 0: x0.800") for line in lines)
