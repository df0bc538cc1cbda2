"""The rollout's series match the controller's own quantities; the ideal reference is eq. (5)."""

import numpy as np
import pytest

from admitgym.control.admittance import AdmittanceController
from admitgym.control.params import LimiterParams
from admitgym.sim import load_scenario, run_scenario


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
