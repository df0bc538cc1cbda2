"""The ensemble's mechanism: the intervals of a fraction and of a mean, claims on hand-made statistics (bounces of
at least min_gap), physical validity flags, the summary over twins and seeds, the runs' dead times."""

from __future__ import annotations

import copy
import itertools
import math

import numpy as np
import pytest

from admitgym.errors import ConfigError
from admitgym.sim.ensemble import (
    CLAIMS,
    DEAD_TIME_INCREMENT,
    Settings,
    binomial_interval,
    bootstrap_mean_interval,
    evaluate_claims,
    invalid_footer,
    lean,
    load_settings,
    physical_flags,
    summarise,
    twin_scenarios,
)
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
    def ctrl(x, gaps):  # gaps: the separations after first contact, ticks
        return {**{s: x for s in SIGNALS}, "f_c_hp": [x] * 6, "contact_gaps": list(gaps), "vibration": x}

    return {
        "contact": {"cN": ctrl(cn, [2, 30, 8]), "cP": ctrl(cp, [])},
        "hand": {"cN": ctrl(cn, []), "cP": ctrl(cp, [])},
        "circle": {"cN": ctrl(cn, []), "cP": ctrl(cp, [])},
        "contact_plus": {"cN": ctrl(3.0, [40])},
        "contact_zero": {"cN": ctrl(0.5, []), "cP": ctrl(0.4, [])},
    }


def test_every_claim_holds_on_statistics_that_show_it():
    assert evaluate_claims(_stats()) == {c: True for c in CLAIMS}


def test_each_claim_fails_on_statistics_that_contradict_it():
    s = _stats()
    s["contact"]["cP"]["contact_gaps"] = [5]  # 10 ms: a bounce
    assert evaluate_claims(s)["bounce"] is False
    s = _stats()
    s["contact"]["cN"]["contact_gaps"] = []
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
    s["contact_zero"]["cP"]["contact_gaps"] = [7]
    assert evaluate_claims(s)["no_bounce_without_dead_time"] is False


def test_a_bounce_is_a_separation_of_at_least_min_gap():
    s = _stats()
    s["contact"]["cP"]["contact_gaps"] = [2, 4, 1]  # chatter of a held contact: no bounce at 5 ticks
    s["contact_zero"]["cN"]["contact_gaps"] = [4]
    assert evaluate_claims(s, 5)["bounce"] is True and evaluate_claims(s, 5)["no_bounce_without_dead_time"] is True
    assert evaluate_claims(s, 1)["bounce"] is False  # every gap counts at 1 tick (the old contact losses)
    assert evaluate_claims(s, 1)["no_bounce_without_dead_time"] is False
    s["contact"]["cN"]["contact_gaps"] = [2, 30, 8]
    assert evaluate_claims(s, 31)["bounce"] is False  # cN's longest separation is 30 ticks
    assert Settings().min_gap_ticks == 5 and Settings(bounce_min_gap=0.0101).min_gap_ticks == 5


def test_physical_flags_on_synthetic_statistics():
    st = Settings()
    ok = {"saturated_fraction": 0.04, "anchor_distance_mean": 0.02, "hand_force_max": 90.0}
    assert physical_flags(ok, st, circle_radius=0.08) == []
    # the reported twin: torque at the cap on 2735 of 3000 ticks, 0.43 m from the anchor on an 8 cm circle
    bad = {"saturated_fraction": 2735 / 3000, "anchor_distance_mean": 0.43, "hand_force_max": 90.0}
    flags = physical_flags(bad, st, circle_radius=0.08)
    assert len(flags) == 2 and "91 %" in flags[0] and "0.430 m > 0.240 m" in flags[1]
    # the distance is checked on the circle only (the hand's grasp offsets its anchor by design)
    assert physical_flags({**ok, "anchor_distance_mean": 0.43}, st) == []
    # the floor: 3 radii of a 2 cm circle is 6 cm, the bound is 10 cm
    assert physical_flags({**ok, "anchor_distance_mean": 0.08}, st, circle_radius=0.02) == []
    assert physical_flags({**ok, "anchor_distance_mean": 0.11}, st, circle_radius=0.02) != []
    assert physical_flags({**ok, "hand_force_max": 301.0}, st) == ["hand force 301 N > 300 N"]
    assert physical_flags({**ok, "hand_force_max": float("nan")}, st) != []  # NaN is not valid
    assert physical_flags({"saturated_fraction": 0.0, "anchor_distance_mean": None, "hand_force_max": None}, st) == []


def test_settings_from_the_config_and_overrides(tmp_path):
    st = load_settings()
    assert st == Settings()  # the shipped config states the defaults
    assert load_settings(None, bounce_min_gap=0.02).min_gap_ticks == 10
    path = tmp_path / "e.yaml"
    path.write_text("kind: twin-ensemble\nvalidity:\n  max_hand_force: 200\n")
    assert load_settings(path).max_hand_force == 200.0 and load_settings(path).bounce_min_gap == 0.010
    path.write_text("kind: twin-ensemble\nvalidity:\n  max_hand_forse: 200\n")
    with pytest.raises(ConfigError, match="max_hand_forse"):
        load_settings(path)


def test_bootstrap_interval_contains_the_mean_and_shrinks_with_more_twins():
    rng = np.random.default_rng(1)
    widths = []
    for n in (8, 32, 128, 512):
        p = rng.integers(0, 5, size=n) / 4  # p of twins on 4 seeds
        lo, hi = bootstrap_mean_interval(p, seed=0)
        assert lo <= p.mean() <= hi and 0 <= lo and hi <= 1
        widths.append(hi - lo)
    assert all(a > b for a, b in itertools.pairwise(widths))
    # about 1/sqrt(n): 64 times the twins, 8 times narrower, within a factor of 1.5
    assert 8 / 1.5 < widths[0] / widths[-1] < 8 * 1.5
    # seeded: the same interval twice; all equal: a point; fewer than 2 twins: no interval
    p = np.array([0.0, 0.25, 1.0, 0.5, 0.75])
    assert bootstrap_mean_interval(p, seed=3) == bootstrap_mean_interval(p, seed=3)
    assert bootstrap_mean_interval([1.0] * 6) == (1.0, 1.0)
    assert all(math.isnan(x) for x in bootstrap_mean_interval([0.5]))


def test_summary_over_twins_and_seeds():
    p = [{"bounce": x} for x in (0.0, 0.25, 0.5, 0.75, 1.0, 1.0)]
    out = summarise(p, ["bounce"], seed=0)["bounce"]
    assert out["mean_p"] == pytest.approx(3.5 / 6)
    lo, hi = out["mean_p_interval95"]
    assert lo <= out["mean_p"] <= hi
    assert out["holds"] == 4 and out["n"] == 6  # p >= 0.5: 2 of 4 seeds counts
    assert out["interval95"] == list(binomial_interval(4, 6))
    assert "percentile" in out["mean_p_interval_method"]
    empty = summarise([], ["bounce"])["bounce"]
    assert empty["n"] == 0 and math.isnan(empty["mean_p"]) and empty["interval95"] == [0.0, 1.0]


def test_lean_and_the_footer_list_the_physically_unstable_twins():
    labels = ["a", "b"]
    flagged = [{"unit": [0.9, 0.5]}, {"unit": [0.7, 0.4]}]
    valid = [{"unit": [0.2, 0.5]}, {"unit": [0.4, 0.6]}]
    rows = lean(flagged, valid, labels)
    assert rows[0][0] == "a" and rows[0][1:] == pytest.approx((0.8, 0.3))
    result = {"n": 4, "diverged_twins": [], "physically_unstable_lean": [
        {"parameter": r[0], "mean_unit_flagged": r[1], "mean_unit_valid": r[2]} for r in rows],
        "physically_unstable": [{"index": 3, "parameters": {"a": 38.0, "b": 2.0},
                                 "runs": {"seed 1: circle.cN": ["torque cap on 91 % of ticks"]}}]}  # fmt: skip
    text = invalid_footer(result)
    assert "1 of 4 twins are physically unstable" in text and "twin 3" in text and "a=38" in text
    assert "torque cap on 91 %" in text and "a 0.80 vs 0.30" in text
    assert invalid_footer({"n": 4, "diverged_twins": [], "physically_unstable": []}) == ""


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
