"""Metrics on synthetic signals with known answers."""

import numpy as np
import pytest

from admitgym.sim.metrics import (
    bounces,
    contact_losses,
    highpass,
    highpass_std,
    physical_stats,
    responsiveness,
    separations,
    window_std,
)

T = 0.002
t = np.arange(1, 5001) * T


def test_window_std_of_a_sine():
    x = 0.3 * np.sin(2 * np.pi * 5 * t) + 7.0
    x[t < 1.0] = 100.0  # outside the window
    assert window_std(x, t, (1.0, 9.0)) == pytest.approx(0.3 / np.sqrt(2), rel=1e-3)
    two = np.column_stack([x, 2 * x])
    assert window_std(two, t, (1.0, 9.0)) == pytest.approx([0.3 / np.sqrt(2), 0.6 / np.sqrt(2)], rel=1e-3)


def test_highpass_keeps_50_hz_and_removes_2_hz():
    slow = 5.0 * np.sin(2 * np.pi * 2 * t)
    fast = 0.2 * np.sin(2 * np.pi * 50 * t)
    s = highpass_std(slow + fast + 3.0, t, (1.0, 9.0), 15.0)
    assert s == pytest.approx(0.2 / np.sqrt(2), rel=0.02)
    y = highpass(slow)
    assert np.std(y[1000:-1000]) < 0.01 * np.std(slow)  # 4th order: 2 Hz is -70 dB at 15 Hz cut-off


def test_contact_losses_count_after_first_contact():
    c = np.array([0, 0, 1, 1, 0, 1, 0, 0, 1, 1], dtype=bool)
    assert contact_losses(c) == 2
    assert contact_losses(np.zeros(5, dtype=bool)) == 0
    assert contact_losses(np.ones(5, dtype=bool)) == 0


def test_responsiveness_error_and_lag():
    ideal = np.sin(2 * np.pi * 1.0 * t)
    lag_ticks = 10
    meas = np.concatenate([np.zeros(lag_ticks), ideal[:-lag_ticks]])
    free = np.ones_like(t, dtype=bool)
    err, lag = responsiveness(meas, ideal, free)
    assert lag == pytest.approx(lag_ticks * T)
    assert err == pytest.approx(np.sqrt(np.mean((meas - ideal) ** 2)), rel=1e-9)
    err0, lag0 = responsiveness(ideal, ideal, free)
    assert err0 == 0.0 and lag0 == 0.0


# ---------------------------------------------------------------- bounces: separations of at least min_gap


def test_separations_and_bounces_on_a_hand_made_flag():
    # ticks: 0-1 before contact (not gaps), contact at 2-3, gap of 2 (4-5), contact 6-8, gap of 5 (9-13),
    # contact 14, gap of 1 still open at the end (15)
    c = [0, 0, 1, 1, 0, 0, 1, 1, 1, 0, 0, 0, 0, 0, 1, 0]
    assert separations(c) == [2, 5, 1]
    assert bounces(c, 5) == 1  # only the 10 ms gap
    assert bounces(c, 6) == 0
    assert bounces(c, 2) == 2
    assert bounces(c, 1) == 3 == contact_losses(c)  # one tick: every transition, the old count


def test_bounces_edge_cases():
    assert separations([0, 0, 0]) == [] and bounces([0, 0, 0], 5) == 0  # never in contact
    assert separations([1, 1, 1]) == [] and bounces([1, 1, 1], 1) == 0  # never lost
    # lost at tick 1 and never regained: a 6-tick separation cut by the end of the run still counts
    assert separations([1, 0, 0, 0, 0, 0, 0]) == [6] and bounces([1, 0, 0, 0, 0, 0, 0], 5) == 1
    # 2-tick chatter (4 ms at 500 Hz), ten times: no bounce at the 10 ms default
    chatter = ([1, 1, 1, 0, 0] * 10) + [1]
    assert contact_losses(chatter) == 10 and bounces(chatter, 5) == 0
    with pytest.raises(ValueError):
        bounces(chatter, 0)


# ---------------------------------------------------------------- physical validity statistics


def test_physical_stats_on_synthetic_arrays():
    n = 100
    sat = np.zeros((n, 6), dtype=bool)
    sat[:7, 0] = True  # 7 ticks with joint 0 at the cap
    sat[5:10, 3] = True  # 5 with joint 3, 2 of them shared: 10 ticks with any joint
    ee = np.zeros((n, 3))
    anchor = np.full((n, 3), np.nan)
    anchor[50:] = (0.2, 0.0, 0.0)  # the hand holds from tick 50, 0.2 m away; ticks without an anchor do not count
    f = np.zeros((n, 3))
    f[60] = (30.0, 40.0, 0.0)  # |f| = 50 N at one tick
    out = physical_stats(sat, ee, anchor, f)
    assert out["saturated_fraction"] == pytest.approx(0.10)
    assert out["anchor_distance_mean"] == pytest.approx(0.2)
    assert out["hand_force_max"] == pytest.approx(50.0)
    bare = physical_stats(sat)  # no hand
    assert bare["anchor_distance_mean"] is None and bare["hand_force_max"] is None
    assert physical_stats(sat, ee, np.full((n, 3), np.nan), f)["anchor_distance_mean"] is None
