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
