"""Eq. (38): the force estimate's signs, the dead zone, and the gravity term from the model."""

import mujoco
import numpy as np
import pytest

from admitgym.sim import Twin, dead_zone, force_estimate, make_scenario


def test_dead_zone():
    assert dead_zone([-10, -6, 0, 5.9, 8], 6.0).tolist() == [-4, 0, 0, 0, 2]


def test_still_arm_gives_zero_force():
    twin = Twin(make_scenario({"sensor": {"current_noise": 0.0}}))
    twin.reset()
    for _ in range(50):
        twin.tick(np.zeros(6))
    f = force_estimate(twin.current, twin.q, twin.torque_constants, 0.0, twin.gravity_torque(twin.q))
    assert np.abs(f).max() < 1e-3
    assert np.abs(twin.gravity_torque(twin.q)[1]) > 1.0  # the shoulder does hold weight
    assert twin.gravity_torque(twin.q)[0] == pytest.approx(0.0, abs=1e-9)  # joint 0 is vertical


def test_push_in_plus_q_gives_positive_force():
    # no joint friction: at rest, Coulomb friction would carry part of a static push (up to frictionloss)
    twin = Twin(make_scenario({"sensor": {"current_noise": 0.0}, "robot": {"frictionloss": 0.0}}))
    twin.reset()
    m, d = twin.model, twin.data
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ee")
    jac = np.zeros((3, m.nv))
    mujoco.mj_jacBody(m, d, jac, None, body)
    push = 20.0 * jac[:, 0] / np.linalg.norm(jac[:, 0])  # 20 N along the +q0 motion of the flange
    expected = jac[:, :6].T @ push  # the joint torques this push exerts
    for _ in range(300):
        d.xfrc_applied[body, :3] = push
        twin.tick(np.zeros(6))
    f = force_estimate(twin.current, twin.q, twin.torque_constants, 0.0, twin.gravity_torque(twin.q))
    assert f[0] > 0
    assert f[0] == pytest.approx(expected[0], rel=0.02)
    f_dz = force_estimate(twin.current, twin.q, twin.torque_constants, 2.0, twin.gravity_torque(twin.q))
    assert f_dz[0] == pytest.approx(f[0] - 2.0)
