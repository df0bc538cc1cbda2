"""Fig. 6(c, d) on the twin: a speedJ step shows the configured dead time and a v_r ramp at slope A*."""

from __future__ import annotations

import math

import numpy as np
import pytest

from admitgym.sim.step_response import ramp_fit, speedj_step

STEP = 0.0005  # physics step, s
PERIOD = 0.002


@pytest.mark.parametrize("dead_time", [0.0, 0.002, 0.004, 0.006, 0.008, 0.012])
@pytest.mark.parametrize("accel", [10.0, 5.0])
def test_a_step_measures_the_configured_dead_time_and_a_ramp_at_a_star(dead_time, accel):
    r = speedj_step({"servo.dead_time": dead_time}, accel=accel, step=0.2, hold_s=0.08)
    assert abs(r.dead_time - dead_time) <= STEP
    assert math.isclose(r.ramp_slope, accel, rel_tol=1e-6)


@pytest.mark.parametrize("dead_time", [0.0005, 0.005, 0.0065, 0.0075])
def test_v_r_sampled_every_2_ms_shows_the_whole_periods_of_a_dead_time(dead_time):
    r = speedj_step({"servo.dead_time": dead_time})
    assert abs(r.dead_time - PERIOD * math.floor(dead_time / PERIOD + 1e-9)) <= 1e-9
    assert math.isclose(r.ramp_slope, 10.0, rel_tol=1e-6)


def test_the_joint_follows_the_target_velocity():
    r = speedj_step({"servo.dead_time": 0.006}, hold_s=0.3)
    assert np.isclose(r.target_qd[-1], 0.2) and abs(r.qd[-1] - 0.2) < 0.01  # v_s follows v_r (Fig. 6)


def test_ramp_fit_on_a_hand_made_ramp():
    t = np.arange(30) * PERIOD
    cmd = np.r_[np.zeros(5), np.ones(25)]
    vr = np.clip((t - t[5] - 0.004) * 50.0, 0.0, 1.0)  # 4 ms late, 50 rad/s^2
    dead, slope = ramp_fit(t, cmd, vr)
    assert math.isclose(dead, 0.004, abs_tol=1e-12) and math.isclose(slope, 50.0, rel_tol=1e-9)
    assert all(math.isnan(x) for x in ramp_fit(t, np.zeros(30), vr))
