"""The UR3e MJCF: kinematics from the DH table, masses, options, and the pole's stiffness."""

import mujoco
import numpy as np
import pytest

from admitgym.sim import Twin, load_model, make_scenario
from admitgym.sim.model import LINK_MASS, TORQUE_LIMITS


def test_default_scene():
    m = load_model()
    assert (m.nq, m.nv, m.nu) == (6, 6, 6)
    assert m.opt.timestep == pytest.approx(0.0005)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "pole") >= 0
    assert np.allclose(m.jnt_actfrcrange[:, 1], TORQUE_LIMITS)
    assert sum(LINK_MASS) == pytest.approx(m.body_mass[2:8].sum())


def test_zero_pose_matches_the_dh_table():
    m = load_model(pole=False)
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    flange = d.xpos[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ee")]
    # UR3e at q = 0: x = a2 + a3, y = -(d4 + d6), z = d1 - d5
    assert flange == pytest.approx([-0.24355 - 0.2132, -(0.13105 + 0.0921), 0.15185 - 0.08535], abs=1e-9)


def test_overrides_rejected_when_unknown():
    with pytest.raises(ValueError, match="unknown model option"):
        load_model(stiffness=3)


@pytest.mark.parametrize("k", [2.0e4, 1.0e5])
def test_pole_static_stiffness_is_what_was_set(k):
    cfg = {"world": {"pole": True, "pole_stiffness": k}, "robot": {"q0": [-2.67, -1.6, 1.6, -1.57, -1.57, 0.0]},
           "sensor": {"current_noise": 0.0}}  # fmt: skip
    twin = Twin(make_scenario(cfg))
    m, d = twin.model, twin.data
    twin.reset()
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ee")
    q = twin.q0.copy()
    q[0] = cfg_angle = -2.6758
    del cfg_angle
    # hold the arm at the contact pose with its servos and push the flange into the pole with 20 N
    twin.servo.reset(q)
    d.qpos[:] = q
    m.actuator_gainprm[0, 0] = 0.0
    m.actuator_biasprm[0, 1] = 0.0
    mujoco.mj_forward(m, d)
    jac = np.zeros((3, 6))
    mujoco.mj_jacBody(m, d, jac, None, body)
    push = -20.0 * jac[:, 0] / np.linalg.norm(jac[:, 0])
    for _ in range(1500):
        d.xfrc_applied[body, :3] = push
        d.ctrl[:] = q
        mujoco.mj_step(m, d, 4)
    assert d.ncon == 1
    f6 = np.zeros(6)
    mujoco.mj_contactForce(m, d, 0, f6)
    stiffness = f6[0] / -d.contact.dist[0]
    assert stiffness == pytest.approx(k, rel=0.05)
