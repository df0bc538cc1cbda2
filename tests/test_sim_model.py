"""The UR3e MJCF: kinematics from the DH table, masses, options, and the pole's stiffness."""

import mujoco
import numpy as np
import pytest

from admitgym.sim import load_model
from admitgym.sim.model import LINK_MASS, TORQUE_LIMITS


def test_default_scene():
    m = load_model()
    # six rigid hinges and the pole's bending mode; per joint a servo (integrator) and its feed-forward
    assert (m.nq, m.nv, m.nu) == (7, 7, 12)
    assert m.opt.timestep == pytest.approx(0.0005)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "pole") >= 0
    assert np.allclose(m.jnt_actfrcrange[:6, 1], TORQUE_LIMITS)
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
