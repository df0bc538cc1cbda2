"""Metrics on synthetic signals with known answers."""

import numpy as np
import pytest

from admitgym.sim.metrics import (
    admittance_tracking,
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


def test_contact_response_impact_ratio_and_settling_time_of_a_decaying_overshoot():
    from admitgym.sim.metrics import contact_response

    tc = 1.0
    contact = t >= tc
    # -1 Nm before contact (gravity), steady -6 Nm from contact with an overshoot to -9 Nm decaying as
    # e^{-(t-tc)/0.1}, reached through a fast 5 ms rise so that the low-pass does not ring
    s = np.clip(t - tc, 0.0, None)
    tau = -1.0 + (-5.0 - 3.0 * np.exp(-s / 0.1)) * (1.0 - np.exp(-s / 0.005))
    impact, settle = contact_response(tau, t, contact, (tc, 4.0), cutoff_hz=100.0)
    # the contact part: peak |tau - (-1)| (the rise eats some of the 3 Nm overshoot) over the 5 Nm step ...
    peak = np.max(np.abs(tau[contact] + 1.0))
    assert impact == pytest.approx(peak / 5.0, rel=0.01)
    # ... above the old figure, the peak over the whole steady torque, which gravity dilutes
    assert impact > np.max(np.abs(tau[contact])) / 6.0 + 0.05
    # band max(0.2 * 6, 0.5) = 1.2 Nm: 3 e^{-s/0.1} = 1.2 at s = 0.1 ln(2.5)
    assert settle == pytest.approx(0.1 * np.log(2.5), abs=3 * T)
    flat = np.where(contact, -6.0, -1.0)
    assert contact_response(flat, t, contact, (tc, 4.0))[1] == pytest.approx(0.0, abs=0.05)
    assert contact_response(flat, t, np.zeros_like(contact), (0.5, 4.0)) == (1.0, 3.5)


def _approach(tau_s: float, pre: float = -2.0, steady: float = -6.0, tc: float = 1.0) -> np.ndarray:
    """A first-order approach from ``pre`` to ``steady`` Nm from tc, time constant tau_s (continuous at tc)."""
    s = np.clip(t - tc, 0.0, None)
    return steady + (pre - steady) * np.exp(-s / tau_s)


def test_force_iae_of_a_first_order_approach_is_its_time_constant():
    from admitgym.sim.metrics import contact_figures

    contact = t >= 1.0
    f = contact_figures(_approach(0.05), t, contact, (1.0, 8.0))
    assert f["force_iae_s"] == pytest.approx(0.05, rel=0.05)
    assert f["tau_pre"] == pytest.approx(-2.0, abs=1e-3)
    assert f["f_ss"] == pytest.approx(-6.0, abs=1e-3)
    assert f["contact_step"] == pytest.approx(-4.0, abs=1e-3)
    slower = contact_figures(_approach(0.2), t, contact, (1.0, 8.0))["force_iae_s"]
    assert slower == pytest.approx(0.2, rel=0.05)
    # a step (low-passed at 15 Hz) is almost 0: only the filter's own smoothing remains
    step = np.where(contact, -6.0, -2.0)
    assert contact_figures(step, t, contact, (1.0, 8.0))["force_iae_s"] < 0.01


def test_force_iae_adds_a_late_excursion_by_its_area_only():
    from admitgym.sim.metrics import contact_figures

    contact = t >= 1.0
    base = _approach(0.05)
    sigma, height = 0.03, 1.5  # a 1.5 Nm, 30 ms Gaussian blip at 5 s: area height sigma sqrt(2 pi)
    blip = height * np.exp(-0.5 * ((t - 5.0) / sigma) ** 2)
    area = height * sigma * np.sqrt(2 * np.pi)
    a = contact_figures(base, t, contact, (1.0, 8.0))
    b = contact_figures(base + blip, t, contact, (1.0, 8.0))
    assert b["force_iae_s"] - a["force_iae_s"] == pytest.approx(area / 4.0, rel=0.03)
    # the last exit from the settling band jumps to the blip: settling_s is what the IAE is robust to
    assert a["settling_s"] < 0.2 < 3.5 < b["settling_s"]


def test_contact_figures_ignore_a_constant_gravity_offset():
    from admitgym.sim.metrics import contact_figures

    contact = t >= 1.0
    base = _approach(0.05) + 0.8 * np.exp(-0.5 * ((t - 1.3) / 0.04) ** 2)
    a = contact_figures(base, t, contact, (1.0, 8.0))
    b = contact_figures(base + 7.5, t, contact, (1.0, 8.0))
    for k in ("impact_ratio", "force_iae_s", "contact_step"):
        assert b[k] == pytest.approx(a[k], rel=1e-6, abs=1e-9)
    assert b["tau_pre"] == pytest.approx(a["tau_pre"] + 7.5)


def test_impact_ratio_of_a_hand_made_50_percent_overshoot_is_1_5():
    from admitgym.sim.metrics import contact_figures

    contact = t >= 1.0
    s = np.clip(t - 1.0, 0.0, None)
    pre, step = -2.0, -4.0  # gravity -2 Nm, then the contact adds -4 Nm and overshoots by half of it
    tau = pre + step * (1.0 - np.exp(-s / 0.005)) + 0.5 * step * np.exp(-0.5 * ((s - 0.3) / 0.05) ** 2)
    f = contact_figures(tau, t, contact, (1.0, 8.0))
    assert f["impact_ratio"] == pytest.approx(1.5, rel=0.01)
    # the old definition, peak over the whole steady torque, reads (2 + 6) / 6: gravity dilutes it
    assert abs(f["impact_ratio"] - 8.0 / 6.0) > 0.1


def test_contact_figures_without_contact_never_settle():
    from admitgym.sim.metrics import contact_figures

    f = contact_figures(np.full_like(t, -3.0), t, np.zeros_like(t, dtype=bool), (0.5, 4.0))
    assert f["impact_ratio"] == 1.0
    assert f["settling_s"] == f["force_iae_s"] == pytest.approx(3.5)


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


def test_admittance_tracking_reports_each_joints_lag_error_and_their_mean():
    t = np.arange(0, 4, 0.002)
    ideal = np.stack([np.sin(2 * np.pi * 0.5 * t), 0.2 * np.sin(2 * np.pi * 0.5 * t)], axis=1)
    meas = ideal + np.array([0.1, 0.0])  # a constant offset on joint 0 only: its RMS error is 0.1
    out = admittance_tracking(meas, ideal, np.ones(len(t), dtype=bool))
    assert out["lag_error_joints"] == pytest.approx([0.1, 0.0], abs=1e-3)
    assert out["lag_error"] == pytest.approx(np.mean(out["lag_error_joints"]))
