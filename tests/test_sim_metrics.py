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


def test_contact_response_impact_ratio_and_settling_time_of_a_decaying_overshoot():
    from admitgym.sim.metrics import contact_response

    tc = 1.0
    contact = t >= tc
    # steady -6 Nm from contact, with an overshoot to -9 Nm decaying as e^{-(t-tc)/0.1} (continuous at tc, so
    # that the low-pass does not ring)
    tau = np.where(contact, -6.0 - 3.0 * np.exp(-(t - tc) / 0.1), -9.0)
    impact, settle = contact_response(tau, t, contact, (tc, 4.0), cutoff_hz=100.0)
    assert impact == pytest.approx(9.0 / 6.0, rel=0.01)
    # band max(0.2 * 6, 0.5) = 1.2 Nm: 3 e^{-s/0.1} = 1.2 at s = 0.1 ln(2.5)
    assert settle == pytest.approx(0.1 * np.log(2.5), abs=3 * T)
    flat = np.where(contact, -6.0, -1.0)
    assert contact_response(flat, t, contact, (tc, 4.0))[1] == pytest.approx(0.0, abs=0.05)
    assert contact_response(flat, t, np.zeros_like(contact), (0.5, 4.0)) == (1.0, 3.5)


def test_contact_response_never_settles_when_the_force_keeps_bouncing():
    from admitgym.sim.metrics import contact_response

    contact = t >= 1.0
    tau = np.where(contact, -6.0 + 4.0 * np.sin(2 * np.pi * 3 * t), 0.0)  # 3 Hz: below the 15 Hz split
    _, settle = contact_response(tau, t, contact, (1.0, 8.0))
    assert settle > 6.5


def test_admittance_tracking_finds_the_delay_and_gain_and_ignores_vibration():
    from admitgym.sim.metrics import admittance_tracking

    ideal = np.sin(2 * np.pi * 0.5 * t)
    d = 15  # 30 ms
    meas = 0.8 * np.concatenate([np.zeros(d), ideal[:-d]])
    free = np.ones_like(t, dtype=bool)
    out = admittance_tracking(meas, ideal, free)
    assert out["tracking_lag_s"] == pytest.approx(d * T)
    assert out["gain"] == pytest.approx(0.8, rel=0.01)
    assert out["gain_error"] == pytest.approx(0.2, rel=0.05)
    shaken = meas + 0.5 * np.sin(2 * np.pi * 40 * t)  # vibration well above the 5 Hz low-pass
    again = admittance_tracking(shaken, ideal, free)
    assert again["lag_error"] == pytest.approx(out["lag_error"], rel=0.02)
    assert again["tracking_lag_s"] == pytest.approx(out["tracking_lag_s"])
    exact = admittance_tracking(ideal, ideal, free)
    assert exact["lag_error"] == pytest.approx(0.0, abs=1e-12) and exact["gain"] == pytest.approx(1.0)


def test_noise_floor_is_the_highpassed_sensor_noise():
    from admitgym.sim.metrics import noise_floor

    rng = np.random.default_rng(0)
    tau = 5.0 + 0.3 * np.sin(2 * np.pi * 40 * t)
    noise = rng.normal(0.0, 0.1, t.size)
    floor = noise_floor(tau + noise, tau, t, (1.0, 9.0))
    # white noise through a 15 Hz high-pass at 500 Hz keeps (250 - 15) / 250 of its power
    assert floor == pytest.approx(0.1 * np.sqrt(1 - 15 / 250), rel=0.05)
    assert noise_floor(tau, tau, t, (1.0, 9.0)) == pytest.approx(0.0, abs=1e-12)
