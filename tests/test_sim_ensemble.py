"""The ensemble's mechanism: the interval of a fraction, claims on hand-made statistics, the runs' dead times."""

from __future__ import annotations

import copy
import math

import pytest

from admitgym.sim.ensemble import CLAIMS, DEAD_TIME_INCREMENT, binomial_interval, evaluate_claims, twin_scenarios
from admitgym.sim.metrics import SIGNALS
from admitgym.sim.unknowns import load_unknowns


def _upper_tail_root(k: int, n: int, alpha: float) -> float:
    def tail(p):
        return sum(math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(k, n + 1))

    a, b = 0.0, 1.0
    for _ in range(100):
        m = (a + b) / 2
        a, b = (m, b) if tail(m) < alpha else (a, m)
    return a


def test_clopper_pearson_against_hand_computed_values():
    # k = 0 and k = n have closed forms: upper = 1 - (alpha/2)^(1/n), lower = (alpha/2)^(1/n)
    lo, hi = binomial_interval(0, 32)
    assert lo == 0.0 and math.isclose(hi, 1 - 0.025 ** (1 / 32), rel_tol=1e-9)
    lo, hi = binomial_interval(32, 32)
    assert math.isclose(lo, 0.025 ** (1 / 32), rel_tol=1e-9) and hi == 1.0
    # 16/32: the lower end is the p at which P(X >= 16 | n = 32, p) = 0.025, found by bisection on the binomial
    # sum (0.318875); the interval is symmetric about 1/2
    lo, hi = binomial_interval(16, 32)
    assert math.isclose(lo, _upper_tail_root(16, 32, 0.025), abs_tol=1e-9) and math.isclose(lo + hi, 1.0, abs_tol=1e-9)
    assert math.isclose(lo, 0.318875, abs_tol=1e-6)
    assert binomial_interval(0, 0) == (0.0, 1.0)


def _stats(cn: float = 2.0, cp: float = 1.0) -> dict:
    def ctrl(x, losses):
        return {**{s: x for s in SIGNALS}, "f_c_hp": [x] * 6, "contact_losses": losses, "vibration": x}

    return {
        "contact": {"cN": ctrl(cn, 3), "cP": ctrl(cp, 0)},
        "hand": {"cN": ctrl(cn, 0), "cP": ctrl(cp, 0)},
        "circle": {"cN": ctrl(cn, 0), "cP": ctrl(cp, 0)},
        "contact_plus": {"cN": ctrl(3.0, 5)},
        "contact_zero": {"cN": ctrl(0.5, 0), "cP": ctrl(0.4, 0)},
    }


def test_every_claim_holds_on_statistics_that_show_it():
    assert evaluate_claims(_stats()) == {c: True for c in CLAIMS}


def test_each_claim_fails_on_statistics_that_contradict_it():
    s = _stats()
    s["contact"]["cP"]["contact_losses"] = 1
    assert evaluate_claims(s)["bounce"] is False
    s = _stats()
    s["contact"]["cN"]["contact_losses"] = 0
    assert evaluate_claims(s)["bounce"] is False
    for table, run in (("lower_table2", "hand"), ("lower_table3", "contact")):
        s = _stats()
        s[run]["cP"]["j"] = 2.0  # equal is not lower
        out = evaluate_claims(s)
        assert out[table] is False and out["lower_all"] is False
    s = _stats()
    s["circle"]["cP"]["f_c_hp"][5] = 2.5
    assert evaluate_claims(s)["lower_table4"] is False and evaluate_claims(s)["lower_all"] is False
    s = _stats()
    s["hand"]["cP"]["q"] = float("nan")  # an empty window is no evidence
    assert evaluate_claims(s)["lower_table2"] is False
    for run, v in (("contact_plus", 1.5), ("contact_zero", 2.5)):
        s = _stats()
        s[run]["cN"]["vibration"] = v
        assert evaluate_claims(s)["dead_time_growth"] is False
    s = _stats()
    s["contact_zero"]["cP"]["contact_losses"] = 2
    assert evaluate_claims(s)["no_bounce_without_dead_time"] is False


def test_a_claim_whose_runs_are_missing_is_none():
    s = copy.deepcopy(_stats())
    del s["circle"], s["contact_plus"]
    out = evaluate_claims(s)
    assert out["lower_table4"] is None and out["lower_all"] is None and out["dead_time_growth"] is None
    assert out["bounce"] is True


@pytest.mark.parametrize("dead_time", [0.004, 0.0055, 0.008])
def test_the_runs_set_the_dead_times_of_claims_c_and_d(dead_time):
    u = load_unknowns()
    values = {p.label: p.value(0.5, 0.0005 if p.multiple_of else None) for p in u.parameters}
    values["servo.dead_time"] = dead_time
    scs = twin_scenarios(u, values, {"duration": 1.0}, ["contact", "contact_plus", "contact_zero", "hand"])
    assert scs["contact"].get("servo.dead_time") == dead_time == scs["hand"].get("servo.dead_time")
    assert math.isclose(scs["contact_plus"].get("servo.dead_time"), dead_time + DEAD_TIME_INCREMENT)
    assert scs["contact_zero"].get("servo.dead_time") == 0.0
    assert all(sc.get("duration") == 1.0 for sc in scs.values())
    assert scs["contact"].get("robot.frictionloss")[0] == values["robot.frictionloss[0]"]
