"""The Twin's readings, as ur_rtde would report them."""

import numpy as np
import pytest

from admitgym.sim import Twin, load_scenario


def test_readings_after_a_tick():
    twin = Twin(load_scenario("contact"))
    twin.reset()
    twin.tick(np.zeros(6), 5.0)
    assert twin.time == pytest.approx(0.002)
    for name in ("q", "qd", "current", "target_qd", "motor_torque", "gravity"):
        assert getattr(twin, name).shape == (6,), name
    assert twin.ee_pos.shape == (3,)
    assert twin.in_contact is False
    assert twin.q == pytest.approx(twin.q0, abs=1e-4)


def test_current_is_torque_over_torque_constant_with_noise():
    twin = Twin(load_scenario("contact", ["sensor.current_noise=0.05"]))
    twin.reset()
    diffs = []
    for _ in range(500):
        twin.tick(np.zeros(6))
        diffs.append(twin.current - twin.motor_torque / twin.torque_constants)
    diffs = np.array(diffs)
    assert np.std(diffs) == pytest.approx(0.05, rel=0.1)
    quiet = Twin(load_scenario("contact", ["sensor.current_noise=0"]))
    quiet.reset()
    quiet.tick(np.zeros(6))
    assert quiet.current == pytest.approx(quiet.motor_torque / quiet.torque_constants)


def test_gravity_torque_holds_the_arm():
    twin = Twin(load_scenario("hand"))
    twin.reset()
    for _ in range(100):
        twin.tick(np.zeros(6))
    assert twin.gravity_torque(twin.q) == pytest.approx(twin.motor_torque, abs=1e-3)
    assert twin.gravity_torque(twin.q) == pytest.approx(twin.gravity, abs=1e-3)


def test_reset_restarts():
    twin = Twin(load_scenario("contact"))
    twin.reset()
    for _ in range(50):
        twin.tick(np.full(6, 0.1))
    twin.reset()
    assert twin.time == 0.0 and np.allclose(twin.q, twin.q0) and np.allclose(twin.target_qd, 0.0)


HAND_AND_POLE = ["world.hand.path=push_hold_release", "world.hand.t_attach=0.1", "world.hand.t_push_end=0.3",
                 "world.hand.t_hold_end=0.4"]  # fmt: skip


def test_the_hand_script_counts_from_hand_t0_and_pushes_away_from_the_pole():
    # the contact scenario with a hand: both in one model; the hand's t = 0 is hand_t0 (the emulator's program start)
    twin = Twin(load_scenario("contact", HAND_AND_POLE))
    twin.reset()
    assert twin.hand_t0 == 0.0 and twin.pole_info  # reset: the script from time 0; the pole is there
    twin.hand_t0 = 0.2
    seen = {}
    while twin.time < 0.7 - 1e-9:
        twin.tick(np.zeros(6))
        seen[round(twin.time, 3)] = (twin.hand.attached, float(np.dot(twin.hand_force, twin.hand.tangent)))
    # attached from 0.2 + 0.1 s to 0.2 + 0.4 s of twin time (the tick at t starts at t - 2 ms)
    assert not any(a for t, (a, _) in seen.items() if t <= 0.3 or t > 0.602)
    assert all(a for t, (a, _) in seen.items() if 0.304 <= t <= 0.6)
    assert all(f == 0.0 for t, (_, f) in seen.items() if t <= 0.3)
    # the push is along +q0: away from the pole, which lies on the -q0 side (contact_angle below q0)
    assert max(f for t, (_, f) in seen.items() if t <= 0.5) > 1.0
    assert twin.cfg["world"]["contact_angle"] < twin.q0[0]
    assert not twin.in_contact
    twin.reset()
    assert twin.hand_t0 == 0.0
