"""UR3e gravity torques (f_g of eq. 38) and the force estimate."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from admitgym.hardware.estimate import ForceEstimator, dead_zone
from admitgym.hardware.gravity import DH_A, DH_ALPHA, DH_D, LINK_COM, LINK_MASS, GravityModel, gravity_torques


def potential_energy(q):
    """m g z of every link's centre of mass, by plain 4x4 DH matrices (an independent implementation)."""
    T = np.eye(4)
    v = 0.0
    for i in range(6):
        ct, st_, ca, sa = math.cos(q[i]), math.sin(q[i]), math.cos(DH_ALPHA[i]), math.sin(DH_ALPHA[i])
        A = np.array([[ct, -st_ * ca, st_ * sa, DH_A[i] * ct], [st_, ct * ca, -ct * sa, DH_A[i] * st_],
                      [0, sa, ca, DH_D[i]], [0, 0, 0, 1]])  # fmt: skip
        T = T @ A
        c = T @ np.array([*LINK_COM[i], 1.0])
        v += LINK_MASS[i] * 9.81 * c[2]
    return v


angles = st.lists(st.floats(-math.pi, math.pi), min_size=6, max_size=6)


@settings(max_examples=40, deadline=None)
@given(angles)
def test_holding_torque_is_the_gradient_of_potential_energy(q):
    h = 1e-6
    expected = []
    for j in range(6):
        qp, qm = list(q), list(q)
        qp[j] += h
        qm[j] -= h
        expected.append((potential_energy(qp) - potential_energy(qm)) / (2 * h))
    np.testing.assert_allclose(gravity_torques(q), expected, atol=1e-5)


def test_known_poses():
    tau = gravity_torques([0, 0, 0, 0, 0, 0])  # arm stretched out horizontally
    assert tau[0] == 0.0 and abs(tau[1]) > 15 and abs(tau[2]) > 5
    np.testing.assert_allclose(gravity_torques([0, -math.pi / 2, 0, -math.pi / 2, 0, 0]), 0, atol=1e-12)  # upright
    heavier = GravityModel(payload_kg=1.0)([0, 0, 0, 0, 0, 0])
    assert abs(heavier[1]) > abs(tau[1]) + 4


def test_dead_zone():
    assert dead_zone(5.0, 6.0) == 0.0 and dead_zone(-6.0, 6.0) == 0.0
    assert dead_zone(8.0, 6.0) == 2.0 and dead_zone(-8.5, 6.0) == -2.5


def test_estimate_is_zero_when_still_and_positive_when_pushed():
    kt = (18.0, 18.0, 9.5, 4.0, 4.0, 4.0)
    q = [0.3, -1.2, 1.0, -1.0, 0.5, 0.0]
    hold = gravity_torques(q) / np.array(kt)
    est = ForceEstimator(kt, [0, 1, 2], [1.0, 1.0, 1.0])
    np.testing.assert_allclose(est(q, hold.tolist()), 0.0, atol=1e-12)
    # a push in +q: the motor resists with less torque than holding needs
    pushed = hold.copy()
    pushed[1] -= 5.0 / kt[1]
    f = est(q, pushed.tolist())
    assert f[1] == 4.0 - 0.0 or math.isclose(f[1], 4.0)
    assert f[0] == 0.0 and est.raw[1] > 0
