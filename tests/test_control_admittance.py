"""The controller of eq. (28): hand-computed steps, the limits under random inputs, the forms agree."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import force_sequences, paper_bounds, valid_params

from admitgym.control import AdmittanceController, BatchAdmittanceController, LimiterParams
from admitgym.control.reference import ReferenceController

P0 = LimiterParams.paper()
T = P0.T
D = P0.M + P0.B * T + P0.K * T**2  # denominator of eq. (17)


def run(ctrl, forces, pd=None):
    """Step through forces of shape (n_steps, n_joints); return q, v, a, j histories."""
    n = forces.shape[1]
    pd = np.zeros_like(forces) if pd is None else pd
    out = {k: np.empty_like(forces) for k in "qvaj"}
    for k in range(forces.shape[0]):
        out["q"][k] = ctrl.step(forces[k], pd[k])
        out["v"][k], out["a"][k], out["j"][k] = ctrl.velocity, ctrl.acceleration, ctrl.jerk
    assert all(x.shape[1] == n for x in out.values())
    return out


def test_first_steps_from_rest_equal_eq17_by_hand():
    f = 1e-3  # small enough that j* stays below Jy = 30 rad/s^3: no limit is active
    c = AdmittanceController(P0, "cP")
    q1 = T**2 * f / D  # eq. (17) with q_{k-1} = q_{k-2} = p_d = 0
    q2 = ((2 * P0.M + P0.B * T) * q1 + T**2 * f) / D
    q3 = ((2 * P0.M + P0.B * T) * q2 - P0.M * q1 + T**2 * f) / D
    got = [c.step([f], [0.0])[0] for _ in range(3)]
    np.testing.assert_allclose(got, [q1, q2, q3], rtol=1e-12)
    np.testing.assert_allclose(c.velocity, [(q3 - q2) / T], rtol=1e-9)
    np.testing.assert_allclose(c.jerk, [(q3 - 3 * q2 + 3 * q1) / T**3], rtol=1e-6)


@pytest.mark.parametrize("pd_amp", [0.0, 0.05])
def test_variants_agree_for_small_forces(pd_amp):
    rng = np.random.default_rng(1)
    n = 2000
    f = (1e-3 * np.sin(np.arange(n) * 0.01) + 2e-4 * rng.normal(size=n))[:, None]
    pd = (-2.67 + pd_amp * (1 - np.cos(np.arange(n) * T)))[:, None]  # a smooth desired motion
    outs = {}
    for variant in ("cP", "cN", "linear"):
        c = AdmittanceController(P0, variant)
        c.reset([-2.67], [-2.67])
        outs[variant] = run(c, f, pd)
    for variant in ("cP", "cN"):
        np.testing.assert_allclose(outs[variant]["q"], outs["linear"]["q"], rtol=0, atol=1e-12)
    assert np.abs(outs["linear"]["j"]).max() < P0.Jy  # really no limit was active


def test_linear_variant_is_eq17_exactly():
    rng = np.random.default_rng(2)
    f = rng.normal(0, 50, (300, 1))
    c = AdmittanceController(P0, "linear")
    q_prev2 = q_prev = 0.0
    for k in range(300):
        qs = ((2 * P0.M + P0.B * T) * q_prev - P0.M * q_prev2 + T**2 * f[k, 0]) / D  # eq. (17), p_d = 0
        q = c.step(f[k], [0.0])[0]
        assert q == pytest.approx(qs, rel=1e-9, abs=1e-15)
        q_prev2, q_prev = q_prev, q


bounds = paper_bounds


@pytest.mark.parametrize("variant", ["cP", "cN"])
def test_large_force_activates_jerk_then_acceleration_then_velocity_limits(variant):
    c = AdmittanceController(P0, variant)
    active = []
    v1 = a1 = 0.0
    for _ in range(1500):
        c.step([100.0], [0.0])
        v, a, j = c.velocity[0], c.acceleration[0], c.jerk[0]
        _, Vt, _, At, _, Jt = bounds(P0, v1, a1, variant)
        hi = min(Vt, At, Jt)
        assert j == pytest.approx(hi, rel=1e-9, abs=1e-6)  # the output sits on the upper bound (28l)
        active.append("V" if hi == Vt else "A" if hi == At else ("Jy" if Jt == P0.Jy else "J"))
        v1, a1 = v, a
    order = [x for i, x in enumerate(active) if i == 0 or active[i - 1] != x]
    if variant == "cP":
        # step 1: the intercept Js/(1+HT) of (28j); then Jy at high acceleration; then A; then V
        first = P0.Js / (1 + P0.H * T)
        assert c is not None and order[:4] == ["J", "Jy", "A", "V"]
        c2 = AdmittanceController(P0, variant)
        c2.step([100.0], [0.0])
        assert c2.jerk[0] == pytest.approx(first, rel=1e-12)
    else:
        assert order[:3] == ["J", "A", "V"]
        c2 = AdmittanceController(P0, variant)
        c2.step([100.0], [0.0])
        assert c2.jerk[0] == pytest.approx(P0.J, rel=1e-12)
    assert c.velocity[0] + P0.P * c.acceleration[0] == pytest.approx(P0.V, rel=1e-9)


def check_limits(p: LimiterParams, variant: str, forces: np.ndarray) -> None:
    c = AdmittanceController(p, variant)
    out = run(c, forces[:, None])
    v, a, j = out["v"][:, 0], out["a"][:, 0], out["j"][:, 0]
    assert np.isfinite(out["q"]).all() and np.isfinite(j).all()
    eps = 1e-12
    assert (np.abs(v + p.P * a) <= p.V * (1 + eps) + eps).all()
    assert (np.abs(a) <= p.A * (1 + eps) + eps).all()
    v1 = np.concatenate([[0.0], v[:-1]])
    a1 = np.concatenate([[0.0], a[:-1]])
    Vb, Vt, Ab, At, Jb, Jt = bounds(p, v1, a1, variant)
    scale = np.maximum.reduce([np.abs(Vb), np.abs(Vt), np.abs(Ab), np.abs(At), np.abs(Jb), np.abs(Jt)])
    tol = 1e-9 * scale
    lo, hi = np.maximum.reduce([Vb, Ab, Jb]), np.minimum.reduce([Vt, At, Jt])
    assert (lo <= hi + tol).all(), "eq. (29): the interval L_k must never be empty"
    assert ((j >= Jb - tol) & (j <= Jt + tol)).all(), "j_k must lie in the jerk interval (28i, 28j)"
    assert ((j >= lo - tol) & (j <= hi + tol)).all()


@settings(max_examples=40)
@given(p=valid_params(), forces=force_sequences())
def test_limits_hold_for_cP_under_random_inputs(p, forces):
    check_limits(p, "cP", forces)


@settings(max_examples=25)
@given(p=valid_params(), forces=force_sequences())
def test_limits_hold_for_cN_under_random_inputs(p, forces):
    check_limits(p, "cN", forces)


def check_against_reference(p, forces, variant):
    """Step for step from the same state: the reference is re-synchronised to the optimised controller's
    positions each tick, so every step compares one application of eq. (28) (a free trajectory is marginally
    stable when K = 0, and rounding differences of 1e-16 that flip a bound grow over thousands of steps)."""
    c, r = AdmittanceController(p, variant), ReferenceController(p, variant)
    hist = [0.0, 0.0, 0.0]  # q_{k-1}, q_{k-2}, q_{k-3} of the optimised controller
    for f in forces:
        q, qr = c.step([f], [0.0])[0], r.step([f], [0.0])[0]
        # the same eq. (28) in float64 with another order of operations: one step differs by rounding only;
        # a wrong term is many orders larger
        scale = 1.0 + abs(hist[0])
        assert q == pytest.approx(qr, rel=0, abs=1e-12 * scale)
        # the jerk is a third difference of positions: its rounding is about eps |q| / T^3
        tol_j = 1e-6 * float(np.max(r.p["J"])) + 1e-13 * scale / p.T**3
        assert c.jerk[0] == pytest.approx(r.jerk[0], rel=1e-6, abs=tol_j)
        hist = [float(q), hist[0], hist[1]]
        r.q[0] = list(hist)


@settings(max_examples=15)
@given(p=valid_params(), forces=force_sequences(max_len=3000), variant=st.sampled_from(["cP", "cN", "linear"]))
def test_optimised_controller_matches_the_line_by_line_transcription(p, forces, variant):
    check_against_reference(p, forces, variant)


@pytest.mark.slow
@settings(max_examples=500, deadline=None)
@given(p=valid_params(), forces=force_sequences(max_len=3000), variant=st.sampled_from(["cP", "cN", "linear"]))
def test_optimised_controller_matches_the_transcription_on_500_examples(p, forces, variant):
    check_against_reference(p, forces, variant)


@pytest.mark.parametrize("variant", ["cP", "cN", "linear"])
def test_batch_gives_the_same_numbers_bit_for_bit(variant):
    rng = np.random.default_rng(3)
    plist = [P0, P0.replace(J=600.0, Js=900.0, Jy=60.0), P0.replace(H=(3000.0, 500.0, 100.0))]
    n, steps = 3, 800
    batch = BatchAdmittanceController(plist, variant, n_joints=n, batch_size=3)
    singles = [AdmittanceController(p, variant, n_joints=n) for p in plist]
    f = rng.normal(0, 30, (steps, 3, n)).cumsum(axis=0) * 0.1
    pd = np.cumsum(rng.normal(0, 1e-4, (steps, 3, n)), axis=0)
    for k in range(steps):
        qb = batch.step(f[k], pd[k])
        for i, s in enumerate(singles):
            qi = s.step(f[k, i], pd[k, i])
            assert np.array_equal(qb[i], qi)
            assert np.array_equal(batch.jerk[i], s.jerk)
            assert np.array_equal(batch.acceleration[i], s.acceleration)


def test_batch_set_params_and_reset_for_one_robot():
    batch = BatchAdmittanceController(P0, "cP", n_joints=1, batch_size=2)
    new = P0.replace(J=1000.0, Js=2000.0)
    batch.set_params(new, index=1)
    batch.reset(np.array([[0.0], [1.0]]), np.array([[0.0], [1.0]]), index=1)
    single = AdmittanceController(new, "cP")
    single.reset([1.0], [1.0])
    for _ in range(50):
        q = batch.step(np.array([[20.0], [20.0]]), np.array([[0.0], [1.0]]))
        assert np.array_equal(q[1], single.step([20.0], [1.0]))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", ["f", "pd"])
def test_non_finite_input_raises_and_keeps_state(bad, where):
    c, twin = AdmittanceController(P0, "cP", 2), AdmittanceController(P0, "cP", 2)
    for _ in range(20):
        c.step([30.0, -5.0], [0.0, 0.0])
        twin.step([30.0, -5.0], [0.0, 0.0])
    before = (c.position, c.velocity, c.acceleration, c.jerk)
    f, pd = [30.0, -5.0], [0.0, 0.0]
    (f if where == "f" else pd)[1] = bad
    with pytest.raises(ValueError, match="non-finite"):
        c.step(f, pd)
    after = (c.position, c.velocity, c.acceleration, c.jerk)
    assert all(np.array_equal(x, y) for x, y in zip(before, after))
    assert np.array_equal(c.step([30.0, -5.0], [0.0, 0.0]), twin.step([30.0, -5.0], [0.0, 0.0]))


def test_batch_non_finite_input_names_the_robot_and_keeps_state():
    b = BatchAdmittanceController(P0, "cN", 1, batch_size=3)
    b.step(np.ones((3, 1)), np.zeros((3, 1)))
    q = b.position.copy()
    f = np.ones((3, 1))
    f[2, 0] = np.nan
    with pytest.raises(ValueError, match=r"robots \[2\]"):
        b.step(f, np.zeros((3, 1)))
    assert np.array_equal(b.position, q)


def test_shape_and_variant_errors():
    with pytest.raises(ValueError, match="variant"):
        AdmittanceController(P0, "cX")
    c = AdmittanceController(P0, "cP", 2)
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        c.step([1.0, 2.0, 3.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="3 joints"):
        AdmittanceController(P0.replace(J=(300.0, 300.0, 300.0)), "cP", 2)


def test_single_form_pickles_and_copies_with_its_state():
    import copy
    import pickle

    c = AdmittanceController(LimiterParams.paper(), "cP", 2)
    for _ in range(5):
        c.step([30.0, -5.0], [0.0, 0.1])
    a, b = pickle.loads(pickle.dumps(c)), copy.deepcopy(c)
    assert np.array_equal(a.velocity, c.velocity) and np.array_equal(b.velocity, c.velocity)
    q = c.step([10.0, 2.0], [0.0, 0.1])
    assert np.array_equal(a.step([10.0, 2.0], [0.0, 0.1]), q) and np.array_equal(b.step([10.0, 2.0], [0.0, 0.1]), q)
