"""The UR3e's figures in admitgym/ur3e.py against the published ones (transcribed from the project's UR3e fact
sheet) and against each other: one joint size, one limit; the DH chain's flange where the hand sum puts it."""

import math

import numpy as np
import pytest

from admitgym import profile, ur3e
from admitgym.hardware import gravity

# Universal Robots, "DH parameters for calculations of kinematics and dynamics", UR3e:
# joint, a [m], d [m], alpha [rad], link mass [kg], centre of mass in the DH link frame [m]
PUBLISHED_DH = [
    ("base", 0.0, 0.15185, math.pi / 2, 1.98, (0.0, -0.02, 0.0)),
    ("shoulder", -0.24355, 0.0, 0.0, 3.4445, (0.13, 0.0, 0.1157)),
    ("elbow", -0.2132, 0.0, 0.0, 1.437, (0.05, 0.0, 0.0238)),
    ("wrist 1", 0.0, 0.13105, math.pi / 2, 0.871, (0.0, 0.0, 0.01)),
    ("wrist 2", 0.0, 0.08535, -math.pi / 2, 0.805, (0.0, 0.0, 0.01)),
    ("wrist 3", 0.0, 0.0921, 0.0, 0.261, (0.0, 0.0, -0.02)),
]
#: Joint sizes and the technical specification's torque (Nm) and speed (rad/s) per size.
JOINT_SIZE = (2, 2, 1, 0, 0, 0)
TORQUE_BY_SIZE = {2: 56.0, 1: 28.0, 0: 12.0}


def test_the_dh_table_masses_and_centres_of_mass_are_the_published_ones():
    assert ur3e.DH_A == tuple(r[1] for r in PUBLISHED_DH)
    assert ur3e.DH_D == tuple(r[2] for r in PUBLISHED_DH)
    assert ur3e.DH_ALPHA == tuple(r[3] for r in PUBLISHED_DH)
    assert ur3e.LINK_MASS == tuple(r[4] for r in PUBLISHED_DH)
    assert ur3e.LINK_COM == tuple(r[5] for r in PUBLISHED_DH)
    assert sum(ur3e.LINK_MASS) == pytest.approx(8.7985)  # the arm's moving links, without the base mount


def test_limits_follow_the_joint_size():
    assert ur3e.TORQUE_LIMITS == tuple(TORQUE_BY_SIZE[s] for s in JOINT_SIZE)
    # pi rad/s for base, shoulder and elbow (sizes 1 and 2), 2 pi rad/s for the wrists (size 0)
    assert ur3e.SPEED_LIMITS == tuple(math.pi if s > 0 else 2 * math.pi for s in JOINT_SIZE)
    assert ur3e.JOINT_LIMITS == ((-2 * math.pi, 2 * math.pi),) * 6
    assert ur3e.PERIOD_S == pytest.approx(1 / 500)  # RTDE at 500 Hz


def test_every_table_has_one_entry_per_joint():
    names = ("JOINT_NAMES", "DH_A", "DH_D", "DH_ALPHA", "LINK_MASS", "LINK_COM", "TORQUE_LIMITS", "SPEED_LIMITS",
             "JOINT_LIMITS")  # fmt: skip
    assert {n: len(getattr(ur3e, n)) for n in names} == dict.fromkeys(names, 6)
    assert ur3e.JOINT_NAMES[0] == "shoulder_pan" and ur3e.JOINT_NAMES[-1] == "wrist_3"
    assert len(set(ur3e.JOINT_NAMES)) == 6
    assert all(len(c) == 3 for c in ur3e.LINK_COM) and all(m > 0 for m in ur3e.LINK_MASS)


def flange(q):
    """The flange's position (m) in the base frame by plain standard-DH matrices."""
    T = np.eye(4)
    for i in range(6):
        ct, st, ca, sa = math.cos(q[i]), math.sin(q[i]), math.cos(ur3e.DH_ALPHA[i]), math.sin(ur3e.DH_ALPHA[i])
        T = T @ np.array([[ct, -st * ca, st * sa, ur3e.DH_A[i] * ct], [st, ct * ca, -ct * sa, ur3e.DH_A[i] * st],
                          [0, sa, ca, ur3e.DH_D[i]], [0, 0, 0, 1]])  # fmt: skip
    return T[:3, 3]


def test_the_flange_at_zero_is_where_the_link_lengths_add_up():
    # all joints at zero: the arm lies along x (a2 + a3), the wrist offsets d4 and d6 along -y, d1 up and d5 down
    a, d = ur3e.DH_A, ur3e.DH_D
    np.testing.assert_allclose(flange([0.0] * 6), [a[1] + a[2], -(d[3] + d[5]), d[0] - d[4]], atol=1e-12)
    # upright: the arm stands on the base axis, the wrist offsets stay horizontal
    up = flange([0.0, -math.pi / 2, 0.0, -math.pi / 2, 0.0, 0.0])
    assert up[2] == pytest.approx(d[0] - a[1] - a[2] + d[4])


def test_the_other_layers_take_the_figures_from_here():
    assert profile.UR3E_SPEED_LIMITS is ur3e.SPEED_LIMITS
    assert profile.UR3E_TORQUE_LIMITS is ur3e.TORQUE_LIMITS
    assert profile.UR3E_JOINT_LIMITS is ur3e.JOINT_LIMITS
    assert gravity.DH_A is ur3e.DH_A and gravity.LINK_MASS is ur3e.LINK_MASS and gravity.LINK_COM is ur3e.LINK_COM
