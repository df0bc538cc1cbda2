"""LimiterParams: Table 1, per-joint values, and one message per violated condition."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from strategies import valid_params

from admitgym.control import LimiterParams


def test_paper_is_table_1():
    p = LimiterParams.paper()
    assert (p.M, p.B, p.K, p.V, p.A, p.J, p.P, p.H, p.Js, p.Jy, p.T) == (
        0.0625, 0.5, 1.0, 1.5, 5.0, 300.0, 0.015, 3000.0, 500.0, 30.0, 0.002,
    )  # fmt: skip
    assert p.M == pytest.approx(p.B**2 / (4 * p.K))  # critical damping, Table 1


def test_per_joint_values_broadcast_and_split():
    p = LimiterParams.paper().replace(J=(300.0, 400.0, 500.0), Js=(600.0, 600.0, 600.0))
    assert p.n_joints == 3
    arr = p.arrays(3)
    np.testing.assert_array_equal(arr["J"], [300.0, 400.0, 500.0])
    np.testing.assert_array_equal(arr["A"], [5.0, 5.0, 5.0])
    assert p.joint(1).J == 400.0 and p.joint(1).Js == 600.0
    with pytest.raises(ValueError, match="given for 3 joints"):
        p.arrays(6)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"M": 0.0}, r"M must be positive \(kg m\^2\), got M=0"),
        ({"B": -0.5}, r"B must be positive .* got B=-0.5"),
        ({"K": -1.0}, r"K must be >= 0"),
        ({"V": math.inf}, r"V must be finite"),
        ({"A": math.nan}, r"A must be finite"),
        ({"T": 0.0}, r"T must be positive"),
        ({"Jy": 300.0}, r"Jy < J < Js violated: Jy=300 >= J=300"),
        ({"Js": 200.0}, r"Jy < J < Js violated: J=300 >= Js=200"),
        ({"P": 0.01}, r"eq. \(32\) violated: P >= A/J - T needs P >= 0.0146667 s, got P=0.01"),
        ({"H": 50.0}, r"eq. \(32\) violated: H >= 1/P needs H >= 66.6667 1/s, got H=50"),
        ({"J": (300.0, 10.0)}, r"Jy < J < Js violated: Jy=30 >= J=10 \(joint 1\)"),
        ({"J": (300.0, 300.0), "Js": (500.0, 500.0, 500.0)}, r"different lengths"),
        ({"A": "fast"}, r"A must be a number"),
        ({"A": True}, r"A must be a number"),
    ],
)
def test_each_condition_has_its_own_message(changes, message):
    with pytest.raises(ValueError, match=message):
        LimiterParams.paper().replace(**changes)


def test_zero_stiffness_is_allowed_for_the_mass_damper_of_experiment_III():
    assert LimiterParams.paper().replace(K=0.0).K == 0.0


def test_from_mapping_rejects_unknown_keys():
    with pytest.raises(ValueError, match=r"unknown limiter parameter\(s\) \['Q'\]"):
        LimiterParams.from_mapping({"Q": 1.0})
    assert LimiterParams.from_mapping(LimiterParams.paper().to_dict()) == LimiterParams.paper()


@given(valid_params())
def test_generated_sets_satisfy_eq32(p):
    assert p.P >= p.A / p.J - p.T and p.H >= 1 / p.P and p.Jy < p.J < p.Js
