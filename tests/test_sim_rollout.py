"""The rollout's series match the controller's own quantities; the ideal reference is eq. (5)."""

import numpy as np
import pytest

from admitgym.control.admittance import AdmittanceController
from admitgym.control.params import LimiterParams
from admitgym.control.schedule import Schedule
from admitgym.sim import load_scenario, run_scenario
from admitgym.sim.rollout import controller_params


def test_series_match_the_controller_and_the_linear_reference():
    r = run_scenario(load_scenario("hand", ["duration=2.5"]), LimiterParams.paper(), "cN")
    n = len(r.t)
    assert r.q.shape == (n, 1) and r.f_c.shape == (n, 6) and r.ee.shape == (n, 3)
    c = AdmittanceController(LimiterParams.paper(), "cN", 1)
    lin = AdmittanceController(LimiterParams.paper(), "linear", 1)
    c.reset(r.q_meas[0, :1] * 0, r.pd[0])
    lin.reset(r.q_meas[0, :1] * 0, r.pd[0])
    v, a, j, ql = [], [], [], []
    for k in range(n):
        c.step(r.f[k], r.pd[k])
        ql.append(lin.step(r.f[k], r.pd[k])[0])
        v.append(c.velocity[0])
        a.append(c.acceleration[0])
        j.append(c.jerk[0])
    assert np.allclose(r.v[:, 0], v, atol=1e-9)
    assert np.allclose(r.a[:, 0], a, atol=1e-6)
    assert np.allclose(r.j[:, 0], j, atol=1e-3)
    assert np.allclose(r.q_ideal[:, 0], ql, atol=1e-9)
    assert np.abs(r.f).max() > 0  # the hand did push past the dead zone


def test_six_joint_profile_is_sliced_to_the_controlled_joints():
    p = LimiterParams.paper().replace(J=(300.0, 350, 350, 350, 350, 350))
    r = run_scenario(load_scenario("contact", ["duration=0.2"]), p, "cP")
    assert r.q.shape[1] == 1


def test_unknown_variant():
    with pytest.raises(ValueError, match="variant"):
        run_scenario(load_scenario("contact", ["duration=0.1"]), None, "cX")


def test_run_scenario_takes_a_schedule():
    p0 = LimiterParams.paper()
    plain = run_scenario("contact", p0)
    same = run_scenario("contact", Schedule((p0, p0), threshold_on=0.5, threshold_off=0.2, dwell=50))
    assert np.array_equal(plain.q, same.q) and np.array_equal(plain.f, same.f)  # identical sets: bit for bit
    assert plain.active_set is None and same.active_set.shape == same.q.shape
    free = p0.replace(J=1000.0, Js=2000.0, Jy=100.0, H=200.0)
    r = run_scenario("contact", Schedule((free, p0), threshold_on=0.5, threshold_off=0.2, dwell=50))
    up = np.flatnonzero(np.diff(r.active_set[:, 0]) == 1) + 1
    assert up.size and (np.abs(r.f[up, 0]) > 0.5).all()  # into the contact set only above threshold_on
    assert not r.active_set[r.t < 0.5].any()  # free motion before the pole
    # a schedule's levels per joint of a six-joint set are sliced to the controlled joints like its symbols
    six = Schedule((free.replace(J=(1000.0,) * 6), p0), threshold_on=[0.5, 9, 9, 9, 9, 9], threshold_off=0.2)
    sliced = controller_params(load_scenario("contact").config, six)
    assert sliced.threshold_on == ((0.5,),) and sliced.sets[0].J == (1000.0,)
