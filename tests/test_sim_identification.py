"""The measuring instruments: the lock-in's rejection of what is not its frequency, the step response's
series on any joint, and the refusal of an unknown measuring point."""

import math

import numpy as np
import pytest

from admitgym.sim.identification import interface_impedance, lockin, velocity_step
from admitgym.sim.scenario import load_scenario

T = 0.002


def test_lockin_rejects_another_frequency_the_more_the_longer_the_record():
    # a 12 Hz sine of 0.7 leaks into the 5 Hz reading only through the drift column: under 0.3 % of its
    # amplitude over 2 s, and less over 6 s
    leaks = []
    for duration in (2.0, 6.0):
        t = np.arange(0, duration, T)
        other = 0.7 * np.sin(2 * np.pi * 12 * t)
        X = lockin(0.2 * np.cos(2 * np.pi * 5 * t - 1.1) + other, t, 5.0)
        leaks.append(abs(lockin(other, t, 5.0)))
        assert abs(X - 0.2 * np.exp(-1.1j)) == pytest.approx(leaks[-1], rel=1e-6)  # the rest is exact
    assert leaks[0] < 0.003 * 0.7 and leaks[1] < leaks[0] / 4


def test_lockin_is_linear_and_reads_a_sine_as_a_quarter_period_lag():
    t = np.arange(0, 1, T)
    a, b = np.cos(2 * np.pi * 10 * t + 0.3), np.sin(2 * np.pi * 10 * t)
    assert lockin(2 * a - 3 * b, t, 10.0) == pytest.approx(2 * lockin(a, t, 10.0) - 3 * lockin(b, t, 10.0))
    assert lockin(b, t, 10.0) == pytest.approx(-1j, abs=1e-12)  # sin = Re(-i e^{iwt})


def test_an_unknown_measuring_point_is_refused_by_name():
    with pytest.raises(ValueError, match=r"where must be 'pole' or 'hand', got 'wall'"):
        interface_impedance("contact", [5.0], where="wall")


def test_a_wrist_step_has_the_configured_dead_time_and_slope():
    # wrist 1 (joint 3), A* = 20 rad/s^2, 0.2 rad/s: a 10 ms ramp after the 6 ms dead time, then v_step held
    sc = load_scenario("contact", ["servo.dead_time=0.006"])
    s = velocity_step(sc, v_step=0.2, accel=20.0, joint=3)
    assert s["dead_time"] == pytest.approx(0.006, abs=1e-12)
    assert s["ramp_slope"] == pytest.approx(20.0, rel=1e-6)
    np.testing.assert_allclose(s["t"], np.arange(1, 201) * T)  # read at the end of each tick
    assert (s["command"][:50] == 0).all() and (s["command"][50:] == 0.2).all()  # the step at t = 0.1 s
    assert s["target_qd"][-1] == pytest.approx(0.2) and s["target_qd"].max() <= 0.2 + 1e-12
    assert abs(s["actual_qd"][-1] - 0.2) < 0.02  # the servo has followed within 10 % by t = 0.4 s
    assert math.isfinite(s["dead_time"])
