"""The world around the arm: the scripted hand's force and grip by hand, the rotation vector, and the pole
placed against the end effector."""

import math

import mujoco
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from admitgym.errors import ConfigError
from admitgym.sim.model import EE_RADIUS, load_model
from admitgym.sim.world import Hand, ee_point, place_pole, rotation_vector, rotation_vector9

PUSH = {"path": "push_hold_release", "t_attach": 0.5, "t_push_end": 2.0, "t_hold_end": 4.0, "push_speed": 0.05,
        "stiffness": 2000.0, "damping": 40.0, "grasp_stiffness": 3000.0, "grasp_damping": 50.0,
        "rot_stiffness": 30.0, "rot_damping": 3.0}  # fmt: skip
CIRCLE = {"path": "circle", "t_attach": 0.0, "stiffness": 3000.0, "damping": 50.0, "circle_radius": 0.08,
          "circle_period": 6.5, "rot_stiffness": 0.0, "rot_damping": 0.0}  # fmt: skip
P0 = np.array([0.3, -0.1, 0.2])
STILL = (0.0, 0.0, 0.0)


def rot(axis, angle):
    """Rodrigues: the rotation by ``angle`` (rad) about the unit vector ``axis``."""
    k = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def flat(R):
    """A 3x3 rotation as the 9 row-major floats the twin passes."""
    return R.reshape(-1).tolist()


def test_the_hand_exerts_nothing_before_it_attaches_and_after_it_lets_go():
    hand = Hand(PUSH, P0, [0.0, 2.0, 0.0])
    assert hand.force(0.49, tuple(P0), STILL) == STILL and not hand.attached
    hand.force(1.0, tuple(P0), STILL)
    assert hand.attached
    assert hand.force(4.0, tuple(P0), STILL) == STILL and not hand.attached
    none = Hand({**PUSH, "path": "none"}, P0, [0.0, 1.0, 0.0])
    assert none.force(1.0, (0.0, 0.0, 0.0), STILL) == STILL and not none.attached


def test_the_push_pulls_the_flange_along_the_unit_tangent_by_hand():
    # t = 1.5 s: the anchor is 0.05 m/s x 1 s = 0.05 m along +y (the tangent [0, 2, 0], normalised) from p0;
    # the flange at p0 moving at 0.01 m/s along y: 2000 x 0.05 + 40 x (0.05 - 0.01) = 101.6 N along y
    hand = Hand(PUSH, P0, [0.0, 2.0, 0.0])
    f = hand.force(1.5, tuple(P0), (0.0, 0.01, 0.0))
    assert f == pytest.approx((0.0, 101.6, 0.0))
    assert hand.anchor == pytest.approx((0.3, -0.05, 0.2))
    # off the path by 1 mm in x: a 2 N restoring force
    assert hand.force(1.5, (0.301, -0.1, 0.2), (0.0, 0.05, 0.0))[0] == pytest.approx(-2.0)


def test_the_grasp_holds_where_the_hand_is_with_the_force_continuous():
    hand = Hand(PUSH, P0, [1.0, 0.0, 0.0])
    p = (0.35, -0.1, 0.2)
    last = hand.force(1.999, p, STILL)
    held = hand.force(2.0, p, STILL)  # the first tick of period B, the flange where it was
    assert held == pytest.approx(last)
    # then a stiffer spring about that grasp point: 1 mm further along x is 3 N less, and it stays put
    anchor = hand.anchor
    assert hand.force(3.0, (p[0] + 0.001, p[1], p[2]), STILL)[0] == pytest.approx(held[0] - 3.0)
    assert hand.anchor == anchor
    hand.reset(P0)  # a new episode forgets the grasp
    assert hand.anchor == tuple(P0) and not hand.attached


def test_the_circle_anchor_runs_one_horizontal_lap_per_period_through_p0():
    hand = Hand(CIRCLE, P0, [0.0, 1.0, 0.0])
    R, T = CIRCLE["circle_radius"], CIRCLE["circle_period"]
    centre = P0 - np.array([R, 0.0, 0.0])
    for t in np.linspace(0.0, T, 9):
        hand.force(float(t), tuple(P0), STILL)
        a = np.array(hand.anchor)
        assert np.linalg.norm(a - centre) == pytest.approx(R) and a[2] == pytest.approx(P0[2])
    hand.force(T / 4, tuple(P0), STILL)
    assert hand.anchor == pytest.approx(tuple(P0 + np.array([-R, R, 0.0])))
    # at t = 0 the anchor is at p0 moving along +y at R 2 pi / T: the force is damping only
    f = hand.force(0.0, tuple(P0), STILL)
    assert f == pytest.approx((0.0, 50.0 * R * 2 * math.pi / T, 0.0))


def test_the_grip_turns_the_flange_back_to_the_orientation_it_took():
    hand = Hand(PUSH, P0, [1.0, 0.0, 0.0])
    R0 = rot([0.3, -0.2, 1.0], 0.7)
    assert hand.torque(flat(R0), (1.0, 1.0, 1.0)) == STILL  # detached: no torque
    hand.force(1.0, tuple(P0), STILL)
    assert hand.torque(flat(R0), STILL) == pytest.approx(STILL)  # takes R0
    turned = rot([0.0, 0.0, 1.0], 0.1) @ R0  # 0.1 rad about +z: 30 x sin(0.1) Nm back about -z
    tau = hand.torque(flat(turned), (0.0, 0.0, 2.0))
    assert tau == pytest.approx((0.0, 0.0, -30.0 * math.sin(0.1) - 3.0 * 2.0), abs=1e-12)


unit = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 0.1)


@settings(max_examples=60, deadline=None)
@given(unit, st.floats(-1.5, 1.5), unit, st.floats(-math.pi, math.pi))
def test_the_rotation_vector_is_the_axis_times_the_sine(axis, angle, axis0, angle0):
    Ra = rot(axis0, angle0)
    Rb = rot(axis, angle) @ Ra
    k = np.asarray(axis) / np.linalg.norm(axis)
    np.testing.assert_allclose(rotation_vector(Ra, Rb), math.sin(angle) * k, atol=1e-12)
    np.testing.assert_allclose(rotation_vector9(flat(Ra), flat(Rb)), rotation_vector(Ra, Rb), atol=1e-15)


@pytest.fixture(scope="module")
def pole_model():
    return load_model(pole=True, hand=False)


WORLD = {"contact_angle": -2.6758, "pole_radius": 0.0125, "pole_stiffness": 1e5, "pole_damping": 20.0,
         "pole_mass": 0.09}  # fmt: skip
Q0 = np.array([-2.67, -1.6, 1.6, -1.57, -1.57, 0.0])


def test_the_pole_touches_the_end_effector_at_the_contact_angle(pole_model):
    m = pole_model
    info = place_pole(m, Q0, {"world": WORLD})
    p, col = ee_point(m, mujoco.MjData(m), np.array([WORLD["contact_angle"], *Q0[1:]]))
    axis_to_ee = np.hypot(p[0] - info["pole_x"], p[1] - info["pole_y"])
    assert axis_to_ee == pytest.approx(EE_RADIUS + WORLD["pole_radius"], rel=1e-6)
    assert info["contact_height"] == pytest.approx(p[2])
    # q0 is above the contact angle, so the pole stands on the side of decreasing q0: the push is along -col
    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "pole_bend")
    np.testing.assert_allclose(m.jnt_axis[jid], -col / np.linalg.norm(col), atol=1e-12)
    assert info["mode_hz"] == pytest.approx(math.sqrt(1e5 / 0.09) / (2 * math.pi))
    assert info["damping_ratio"] == pytest.approx(20.0 / (2 * math.sqrt(1e5 * 0.09)))


@pytest.mark.parametrize(("field", "value"), [("pole_stiffness", 0.0), ("pole_mass", -0.1)])
def test_a_pole_without_stiffness_or_mass_is_refused_with_both_values(pole_model, field, value):
    world = {**WORLD, field: value}
    with pytest.raises(ConfigError, match=rf"world\.pole_stiffness and world\.pole_mass must be > 0, got "
                                          rf"{world['pole_stiffness']} and {world['pole_mass']}"):  # fmt: skip
        place_pole(pole_model, Q0, {"world": world})
