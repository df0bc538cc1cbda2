"""The describing function (eq. 34-36) and the harmonic balance (eq. 37)."""

from __future__ import annotations

import numpy as np
import pytest

from admitgym.control import LimiterParams
from admitgym.control.describing import (
    dead_time_first_order,
    describing_function,
    discrete_linear_admittance,
    harmonic_balance,
    linear_admittance,
)

P0 = LimiterParams.paper()


@pytest.mark.parametrize("variant", ["cP", "cN"])
def test_small_amplitude_equals_the_linear_admittance_eq35(variant):
    w = np.array([0.5, 1.0, 2.0, 4.0])  # omega T << 1, where eq. (17) is eq. (5)
    psi = describing_function(P0, [1e-5], w, variant=variant)[0]
    np.testing.assert_allclose(psi, linear_admittance(P0, w), rtol=0.01)


def test_small_amplitude_equals_the_discrete_linear_controller_at_all_frequencies():
    w = np.geomspace(1.0, 1000.0, 7)
    psi = describing_function(P0, [1e-6], w, variant="cP")[0]
    np.testing.assert_allclose(psi, discrete_linear_admittance(P0, w), rtol=0.005)


@pytest.mark.parametrize("variant", ["cP", "cN"])
def test_magnitude_does_not_increase_with_amplitude_eq36(variant):
    U = np.geomspace(1e-3, 1e3, 25)
    w = np.array([5.0, 20.0])
    mag = np.abs(describing_function(P0, U, w, variant=variant))
    assert (np.diff(mag, axis=0) <= 1e-9 + 0.02 * mag[:-1]).all()  # non-increasing, to 2 % ripple
    assert (mag[-1] < 0.1 * mag[0]).all()  # and the limits really bite at large U


def test_describing_function_rejects_bad_grids():
    with pytest.raises(ValueError, match="amplitudes"):
        describing_function(P0, [0.0], [1.0])
    with pytest.raises(ValueError, match="Nyquist"):
        describing_function(P0, [1.0], [2000.0])


def test_harmonic_balance_linear_stability_matches_the_analytic_margin():
    plant = dead_time_first_order(0.006, 15.0)
    soft = harmonic_balance(P0, plant, 1.0, variant="linear")
    stiff = harmonic_balance(P0, plant, 2000.0, variant="linear")
    assert soft.linear_stable and not stiff.linear_stable
    assert soft.limit_cycles == () and stiff.limit_cycles == ()  # no limit cycles without limiters


def test_limiters_turn_divergence_into_a_stable_limit_cycle():
    plant = dead_time_first_order(0.006, 15.0)
    hb = harmonic_balance(P0, plant, 2000.0, variant="cP")
    assert not hb.linear_stable
    assert hb.limit_cycles, "an unstable linear loop with limits must settle on a limit cycle"
    lc = hb.limit_cycles[0]
    assert lc.stable
    # the loop equation (37) holds at the predicted point, to the grid's resolution
    psi = describing_function(P0, [lc.amplitude], [lc.omega], variant="cP")[0, 0]
    L = 2000.0 * plant(np.array([lc.omega]))[0] * psi
    assert abs(L + 1) < 0.35
