"""The calibration objective on hand-made statistics."""

from __future__ import annotations

import math

import numpy as np

from admitgym.sim.fit import (
    FIT_SIGNALS,
    PENALTY,
    PREDICT_SIGNALS,
    log_ratios,
    objective,
    paper_values,
    population_size,
    start_point,
)  # fmt: skip
from admitgym.sim.paper import PAPER
from admitgym.sim.unknowns import load_unknowns


def test_paper_values_are_the_tables_and_fig6():
    p = paper_values()
    assert p["fig6.dead_time"] == 0.006 and p["fig6.ramp_slope"] == 10.0
    assert p["table3.cN.f_c"] == PAPER["contact"]["cN"]["f_c"] and p["table2.cP.a"] == PAPER["hand"]["cP"]["a"]
    assert p["table4.cP.f_c_hp5"] == PAPER["circle"]["cP"]["f_c_hp"][5]
    assert len(FIT_SIGNALS) == 12 and len(PREDICT_SIGNALS) == 22 and set(FIT_SIGNALS + PREDICT_SIGNALS) <= set(p)


def test_the_objective_is_zero_at_the_paper_and_symmetric_in_the_log():
    p = paper_values()
    assert objective(p, p) == 0.0
    double = {k: 2 * v for k, v in p.items()}
    half = {k: v / 2 for k, v in p.items()}
    assert math.isclose(objective(double, p), math.log(2) ** 2)
    assert math.isclose(objective(double, p), objective(half, p))
    one_off = dict(p, **{"table3.cP.j": 3 * p["table3.cP.j"]})
    assert math.isclose(objective(one_off, p), math.log(3) ** 2 / len(FIT_SIGNALS))
    # only the fitted signals count
    assert objective(dict(p, **{"table2.cN.q": 100.0}), p) == 0.0


def test_a_missing_statistic_is_penalised_in_the_objective_and_nan_in_reports():
    p = paper_values()
    bad = dict(p, **{"table3.cN.q": float("nan"), "table3.cP.q": 0.0})
    r = log_ratios(bad, p, FIT_SIGNALS)
    assert r["table3.cN.q"] == PENALTY == r["table3.cP.q"]
    assert math.isclose(objective(bad, p), 2 * PENALTY**2 / len(FIT_SIGNALS))
    assert math.isnan(log_ratios(bad, p, FIT_SIGNALS, float("nan"))["table3.cN.q"])


def test_the_search_starts_from_the_shipped_twin_and_sizes_its_population():
    u = load_unknowns()
    x0 = start_point(u, {})
    values = u.values(x0)
    assert values["servo.dead_time"] == 0.006 and values["robot.armature*"] == 1.0
    assert np.all((0 <= x0) & (x0 <= 1))
    assert population_size(5, 8) == 5 and population_size(200, 8) == 32 and population_size(60, 8) == 10
