"""The reward terms (admitgym/envs/scoring.py) on hand-made metrics, derived by hand."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from admitgym.envs.scoring import RESPONSE_FLOORS, RewardWeights, response_floor, reward_terms


def _m(vib: float, resp: float, kind: str = "lag_error", losses: int = 0, viol: int = 0) -> dict:
    return {"vibration": vib, "response": resp, "response_kind": kind, "contact_losses": losses, "violations": viol}


REF = _m(0.02, 0.01)


def test_table1_against_itself_scores_zero_less_its_own_penalties():
    t = reward_terms(_m(0.02, 0.01, losses=2, viol=25), _m(0.02, 0.01, losses=2, viol=25), RewardWeights())
    assert t["reward_vibration"] == t["reward_responsiveness"] == t["reward_response_hinge"] == 0.0
    assert t["reward"] == pytest.approx(-2.0 - 25 / 50)


def test_within_the_margin_only_the_log_terms_act():
    t = reward_terms(_m(0.01, 0.0105), REF, RewardWeights())  # half the vibration, 5 % slower
    assert t["reward_vibration"] == pytest.approx(np.log(2))
    assert t["reward_responsiveness"] == pytest.approx(-np.log(1.05))
    assert t["reward_response_hinge"] == 0.0
    assert t["reward"] == pytest.approx(np.log(2) - np.log(1.05))


def test_beyond_the_margin_the_hinge_makes_a_sluggish_corner_lose():
    # 6.3x the lag for 6.3x less vibration: the log terms cancel, the hinge is 10 ln(6.3 / 1.1)
    t = reward_terms(_m(0.02 / 6.3, 0.063), REF, RewardWeights())
    assert t["reward_vibration"] + t["reward_responsiveness"] == pytest.approx(0.0, abs=1e-12)
    assert t["reward_response_hinge"] == pytest.approx(-10.0 * np.log(6.3 / 1.1))
    assert t["reward"] == pytest.approx(-10.0 * np.log(6.3 / 1.1))
    # faster than Table 1 is never hinged
    assert reward_terms(_m(0.02, 0.002), REF, RewardWeights())["reward_response_hinge"] == 0.0
    # its weight 0 gives the log-ratio reward back; the margin moves the knee
    off = reward_terms(_m(0.02 / 6.3, 0.063), REF, RewardWeights(response_hinge=0.0))
    assert off["reward"] == pytest.approx(0.0, abs=1e-12)
    wide = reward_terms(_m(0.02, 0.015), REF, RewardWeights(response_margin=0.6))
    assert wide["reward_response_hinge"] == 0.0


@given(st.floats(0.001, 0.5), st.floats(1e-4, 1.0))
def test_the_reward_is_the_sum_of_its_terms_and_the_hinge_is_never_a_bonus(vib, resp):
    t = reward_terms(_m(vib, resp), REF, RewardWeights())
    parts = [v for k, v in t.items() if k.startswith("reward_")]
    assert t["reward"] == pytest.approx(sum(parts))
    assert t["reward_response_hinge"] <= 0.0
    lr = np.log(max(resp, 1e-4) / 0.01)
    assert t["reward_response_hinge"] == pytest.approx(-10.0 * max(0.0, lr - np.log(1.1)), abs=1e-12)


def test_the_contact_response_kind_has_its_floor():
    assert response_floor("force_iae_s") == RESPONSE_FLOORS["force_iae_s"] == 0.01
    t = reward_terms(_m(0.02, 0.001, "force_iae_s"), _m(0.02, 0.004, "force_iae_s"), RewardWeights())
    assert t["reward_responsiveness"] == 0.0  # both below the 0.01 s floor: no ratio from the filter's own lag
    with pytest.raises(ValueError, match="settle"):
        response_floor("settle")


def test_weights_must_be_non_negative_numbers():
    with pytest.raises(ValueError, match="response_hinge"):
        RewardWeights(response_hinge=-1.0)
    with pytest.raises(ValueError, match="response_margin"):
        RewardWeights(response_margin="0.1")


def _mj(vib, lag, ref_vib=(0.02, 0.02), ref_lag=(0.01, 0.01)):
    return (
        {**_m(float(np.mean(vib)), float(np.mean(lag))), "vibration_joints": list(vib), "lag_error_joints": list(lag)},
        {**_m(float(np.mean(ref_vib)), float(np.mean(ref_lag))), "vibration_joints": list(ref_vib),
         "lag_error_joints": list(ref_lag)},
    )  # fmt: skip


def test_per_joint_the_log_ratios_and_the_hinge_are_means_over_the_joints():
    # joint 0: half the vibration and 21 % slower (11 % beyond the 10 % margin); joint 1: as Table 1
    m, ref = _mj((0.01, 0.02), (0.0121, 0.01))
    t = reward_terms(m, ref, RewardWeights(), per_joint=True)
    assert t["log_vibration_ratio"] == pytest.approx(np.log(2) / -2)
    assert t["log_responsiveness_ratio"] == pytest.approx(np.log(1.21) / 2)
    assert t["reward_response_hinge"] == pytest.approx(-10.0 * (np.log(1.21) - np.log(1.1)) / 2)
    # a light joint counts as much as a heavy one: the mean torque would hide joint 1's doubling
    m, ref = _mj((0.5, 0.004), (0.01, 0.01), ref_vib=(0.5, 0.002))
    assert reward_terms(m, ref, RewardWeights())["log_vibration_ratio"] == pytest.approx(np.log(0.504 / 0.502))
    assert reward_terms(m, ref, RewardWeights(), per_joint=True)["log_vibration_ratio"] == pytest.approx(np.log(2) / 2)


def test_per_joint_table1_against_itself_scores_zero_and_contact_uses_its_one_response():
    m, _ = _mj((0.01, 0.03), (0.02, 0.005))
    assert reward_terms(m, m, RewardWeights(), per_joint=True)["reward"] == 0.0
    c = {**m, "response_kind": "force_iae_s", "response": 0.1}
    ref = {**c, "response": 0.05}
    t = reward_terms(c, ref, RewardWeights(), per_joint=True)
    assert t["log_responsiveness_ratio"] == pytest.approx(np.log(2))  # the force IAE, on every joint


def test_per_joint_a_shoulders_gain_cannot_buy_a_wrists_loss():
    # joint 0 at half Table 1's vibration, joint 1 at 1.5x: the mean log-ratio is ln(0.75) / 2 < 0 (a gain), but
    # joint 1's excess over the 10 % margin costs 10 (ln 1.5 - ln 1.1) / 2, far more
    m, ref = _mj((0.01, 0.03), (0.01, 0.01))
    t = reward_terms(m, ref, RewardWeights(), per_joint=True)
    assert t["reward_vibration"] == pytest.approx(-np.log(0.75) / 2)
    assert t["reward_joint_vibration_hinge"] == pytest.approx(-10.0 * (np.log(1.5) - np.log(1.1)) / 2)
    assert t["reward"] < 0
    assert reward_terms(m, ref, RewardWeights(joint_vibration_hinge=0.0), per_joint=True)["reward"] > 0
    # one set for every joint: the term is 0
    assert reward_terms(m, ref, RewardWeights())["reward_joint_vibration_hinge"] == 0.0
