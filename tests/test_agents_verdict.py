"""The tuned-or-not rule (agents/verdict.py) on hand-made evaluation results."""

from __future__ import annotations

import pytest

from agents.verdict import declared_use, verdict


def _results(v=(0.8, 0.7, 0.9), r=(1.05, 0.95, 1.2), losses=0, viol=0, scen=("contact", "hand")):
    iv = {
        "vibration": dict(zip(("ratio", "ci_low", "ci_high"), v)),
        "response": dict(zip(("ratio", "ci_low", "ci_high"), r)),
        "contact_losses": {"diff": losses, "ci_low": 0, "ci_high": losses},
        "violations": {"diff": viol, "ci_low": 0, "ci_high": viol},
    }
    return {s: {"profile": {"intervals": iv, "response_kind": "lag_error", "contexts": 4, "episodes": 8}}
            for s in scen}  # fmt: skip


def test_a_profile_better_on_every_count_is_tuned():
    v = verdict(_results(), "mixed")
    assert v["tuned"] and v["line"].startswith("TUNED")


@pytest.mark.parametrize(
    ("kw", "failing"),
    [
        ({"v": (0.9, 0.8, 1.01)}, "vibration ratio CI high < 1"),  # less vibration, but inside the noise
        ({"r": (1.3, 1.1, 1.5)}, "ratio CI low <= 1"),  # slower beyond the noise
        ({"losses": 1}, "extra contact losses"),
        ({"viol": 4}, "extra violations"),
    ],
)
def test_each_failed_condition_means_not_tuned_and_the_line_says_deploy_table1(kw, failing):
    v = verdict(_results(**kw), "mixed")
    assert not v["tuned"]
    assert v["line"].startswith("NOT TUNED") and failing in v["line"] and "paper-table1.yaml" in v["line"]


def test_declared_use_and_missing_scenarios():
    assert declared_use(["contact"]) == "contact" and declared_use(["hand", "contact"]) == "mixed"
    assert verdict(_results(scen=("contact",)), "contact")["tuned"]
    with pytest.raises(ValueError, match="hand"):
        verdict(_results(scen=("contact",)), "mixed")
    with pytest.raises(ValueError, match="declared use"):
        verdict(_results(), "walking")
