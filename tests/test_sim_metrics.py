"""Metrics on synthetic signals with known answers."""

import numpy as np
import pytest

from admitgym.sim.metrics import contact_losses, highpass, highpass_std, responsiveness, window_std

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
