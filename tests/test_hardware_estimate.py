"""Eq. (38) of the runner, f = dzn_[-F,F](-k_t c + f_g(p_s)), against hand-derived values."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from admitgym.hardware.estimate import ForceEstimator, dead_zone, finite
from admitgym.hardware.gravity import GravityModel

KT = (18.0, 18.0, 9.5, 4.0, 4.0, 4.0)
UPRIGHT = [0.0, -math.pi / 2, 0.0, -math.pi / 2, 0.0, 0.0]  # every link above the shoulder: f_g = 0


class FixedGravity(GravityModel):
    """A holding torque that does not depend on q (Nm), so f can be worked out by hand."""

    def __init__(self, torques):
        super().__init__()
        self.fixed = list(torques)

    def torques(self, q):
        return list(self.fixed)


@given(st.floats(-1e3, 1e3), st.floats(0.0, 50.0))
def test_the_dead_zone_shrinks_by_f_and_keeps_the_sign(x, width):
    y = dead_zone(x, width)
    assert y == pytest.approx(math.copysign(max(abs(x) - width, 0.0), x), abs=1e-9)
    assert dead_zone(-x, width) == -y  # odd
    assert abs(y) <= abs(x)


def test_the_dead_zone_is_continuous_at_its_edges():
    assert dead_zone(6.0 + 1e-9, 6.0) == pytest.approx(1e-9, abs=1e-15)
    assert dead_zone(-6.0 - 1e-9, 6.0) == pytest.approx(-1e-9, abs=1e-15)
    assert dead_zone(3.0, 0.0) == 3.0 and dead_zone(0.0, 0.0) == 0.0  # F = 0: the raw estimate itself


def test_minus_kt_c_plus_fg_with_the_dead_zone_by_hand():
    # joint 1: -18 x (-0.5) + 2 = 11, less F = 6: 5. joint 2: -9.5 x 1 + (-1) = -10.5, plus F = 3: -7.5
    # joint 4: -4 x 0.25 + 0.5 = -0.5, inside F = 1: 0
    fg = [100.0, 2.0, -1.0, 100.0, 0.5, 100.0]
    est = ForceEstimator(KT, [1, 2, 4], [6.0, 3.0, 1.0], gravity=FixedGravity(fg))
    current = [9.0, -0.5, 1.0, 9.0, 0.25, 9.0]
    f = est([0.0] * 6, current)
    assert f == pytest.approx([5.0, -7.5, 0.0])
    assert est.raw == pytest.approx([11.0, -10.5, -0.5])  # before the dead zone


def test_each_controlled_joint_reads_its_own_robot_joint():
    # joint order in `joints` decides the output order; k_t, c and f_g come from the robot joint index
    fg = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    current = [0.0, 0.0, 0.0, -1.0, 0.0, -2.0]
    est = ForceEstimator(KT, [5, 3], [0.0, 0.0], gravity=FixedGravity(fg))
    assert est([0.0] * 6, current) == pytest.approx([8.0, 4.0])


def test_with_the_ur3e_gravity_the_upright_arm_needs_no_holding_torque():
    # f_g = 0 upright, so f is -k_t c less the dead zone: a current of -1 A on the shoulder is a +18 Nm push
    est = ForceEstimator(KT, [0, 1, 2], [2.0, 2.0, 2.0])
    f = est(UPRIGHT, [0.0, -1.0, 0.5, 0.0, 0.0, 0.0])
    assert f == pytest.approx([0.0, 16.0, -2.75], abs=1e-9)  # 18 - 2; -4.75 + 2


def test_a_payload_changes_the_estimate_of_a_held_arm():
    # the current that holds the bare arm still reads as a push when the model carries 1 kg more
    q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    bare = GravityModel().torques(q)
    hold = [t / k for t, k in zip(bare, KT)]
    assert ForceEstimator(KT, [1], [0.0])(q, hold) == pytest.approx([0.0], abs=1e-9)
    loaded = ForceEstimator(KT, [1], [0.0], gravity=GravityModel(payload_kg=1.0))(q, hold)
    assert abs(loaded[0]) > 1.0


@pytest.mark.parametrize(
    ("kt", "joints", "zones", "message"),
    [
        (KT[:5], [0], [1.0], "torque_constants must have 6 values, got 5"),
        ((*KT, 1.0), [0], [1.0], "torque_constants must have 6 values, got 7"),
        (KT, [0, 1], [1.0], r"one value per controlled joint \(2\)"),
    ],
)
def test_refusals_name_the_count(kt, joints, zones, message):
    with pytest.raises(ValueError, match=message):
        ForceEstimator(kt, joints, zones)


def test_finite():
    assert finite([0.0, -1e300, 5]) and finite([])
    assert not finite([1.0, math.nan]) and not finite([math.inf]) and not finite([-math.inf, 0.0])
