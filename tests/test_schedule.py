"""The scheduled limiter: the switching rule by hand, and eq. (28) across switches (continuity, the active set's
bounds, L_k never empty, a switch at the worst moment), the single and batch forms bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import force_sequences, paper_bounds, valid_params, valid_schedules

from admitgym.control import AdmittanceController, BatchAdmittanceController, LimiterParams
from admitgym.control.schedule import Schedule, switch_arrays, switch_floats

P0 = LimiterParams.paper()
T = P0.T
#: A more responsive set valid with Table 1's P = 15 ms: eq. (32) needs J >= A/(P+T) = 294 rad/s^3, H >= 66.7 1/s.
FREE = P0.replace(J=1500.0, Js=3000.0, Jy=100.0, H=200.0)


def bounds(p: LimiterParams, v1: float, a1: float, variant: str = "cP"):
    """(lo, hi) of (28k), the jerk interval (28i, 28j) and a rounding tolerance, from v_{k-1}, a_{k-1}."""
    Vb, Vt, Ab, At, Jb, Jt = paper_bounds(p, v1, a1, variant)
    tol = 1e-9 * max(abs(Vb), abs(Vt), abs(Ab), abs(At), abs(Jb), abs(Jt))
    return max(Vb, Ab, Jb), min(Vt, At, Jt), Jb, Jt, tol


# -- construction -------------------------------------------------------------------------------------------
def test_only_the_jerk_limits_may_differ_and_the_error_names_the_field():
    for field, value in (("M", 0.1), ("B", 0.6), ("K", 2.0), ("V", 1.0), ("A", 4.0), ("P", 0.02)):
        with pytest.raises(ValueError, match=rf"sets\[1\]\.{field}: every set must share"):
            Schedule((P0, FREE.replace(**{field: value})), threshold_on=2.0, threshold_off=1.0)
    with pytest.raises(ValueError, match=r"sets\[1\]\.T"):
        Schedule((P0, FREE.replace(T=0.001)), threshold_on=2.0, threshold_off=1.0)
    # a scalar and an equal per-joint value are the same
    Schedule((P0, FREE.replace(M=(0.0625, 0.0625))), threshold_on=2.0, threshold_off=1.0)


def test_every_set_must_satisfy_eq32():
    # LimiterParams itself refuses a set that breaks eq. (32); the schedule re-checks each set by index
    with pytest.raises(ValueError, match=r"eq\. \(32\)"):
        P0.replace(J=200.0, Js=400.0)  # A/J - T = 23 ms > P = 15 ms
    bad = P0.replace(J=1500.0, Js=3000.0)
    object.__setattr__(bad, "H", 10.0)  # bypass construction: H < 1/P
    with pytest.raises(ValueError, match=r"sets\[1\]: eq. \(32\) violated: H >= 1/P"):
        Schedule((P0, bad), threshold_on=2.0, threshold_off=1.0)


def test_thresholds_need_hysteresis_order_and_one_level_per_boundary():
    with pytest.raises(ValueError, match="hysteresis"):
        Schedule((FREE, P0), threshold_on=1.0, threshold_off=1.0)
    with pytest.raises(ValueError, match="needs 2 level"):
        Schedule((FREE, FREE, P0), threshold_on=3.0, threshold_off=1.0)
    with pytest.raises(ValueError, match="must increase"):
        Schedule((FREE, FREE, P0), threshold_on=(3.0, 2.5), threshold_off=(1.0, 2.0))
    with pytest.raises(ValueError, match="no thresholds"):
        Schedule((P0,), threshold_on=1.0)
    with pytest.raises(ValueError, match="dwell"):
        Schedule((FREE, P0), threshold_on=2.0, threshold_off=1.0, dwell=-1)
    with pytest.raises(ValueError, match=r"threshold_off\[0\]: must be finite and >= 0"):
        Schedule((FREE, P0), threshold_on=2.0, threshold_off=-1.0)
    s = Schedule((FREE, P0), threshold_on=[2.0, 3.0], threshold_off=1.0)  # per joint, two joints
    assert s.n_joints == 2 and s.threshold_on == ((2.0, 3.0),)
    d = s.to_dict()
    assert Schedule(tuple(LimiterParams(**p) for p in d.pop("sets")), **d) == s


# -- the rule ---------------------------------------------------------------------------------------------
def test_hysteresis_and_dwell_by_hand():
    s = Schedule((FREE, P0), threshold_on=2.0, threshold_off=1.0, dwell=3)
    active, ticks = s.initial_state(1)
    seq = [0.5, 2.5, 0.0, 0.0, 0.0, 0.0, 1.5, 2.0, 0.9, -2.1, -0.5, -0.5, -0.5]
    got = []
    for f in seq:
        active, ticks = s.switch([f], active, ticks)
        got.append((int(active[0]), int(ticks[0])))
    # 2.5 > on: up; then the dwell holds set 1 for 3 steps although |f| < off; the 4th step goes down;
    # 1.5 and 2.0 are inside the hysteresis band (2.0 is not > 2.0); 0.9 < off but set 0 already; |-2.1| > on
    assert got == [(0, 3), (1, 0), (1, 1), (1, 2), (1, 3), (0, 0), (0, 1), (0, 2), (0, 3), (1, 0), (1, 1),
                   (1, 2), (1, 3)]  # fmt: skip


def test_three_sets_jump_levels_in_one_step_when_the_dwell_allows():
    s = Schedule((FREE, FREE.replace(J=800.0, Js=1600.0), P0), threshold_on=(2.0, 5.0), threshold_off=(1.0, 4.0))
    a, t = s.switch([10.0, 3.0, 0.5], *s.initial_state(3))
    assert a.tolist() == [2, 1, 0]
    a, t = s.switch([0.0, 4.5, 0.5], a, t)
    assert a.tolist() == [0, 1, 0]


@settings(max_examples=60)
@given(s=valid_schedules(), forces=force_sequences(max_len=500), n=st.integers(1, 3))
def test_the_float_rule_is_the_array_rule(s, forces, n):
    on, off = s.levels(n)
    fa = np.abs(np.stack([np.roll(forces, i) for i in range(n)], axis=1))
    a, t = s.initial_state(n)
    al, tl = a.tolist(), t.tolist()
    for row in fa:
        a, t = switch_arrays(row, a, t, on, off, s.dwell)
        al, tl = switch_floats(row.tolist(), al, tl, on.T.tolist(), off.T.tolist(), s.dwell)
        assert a.tolist() == al and t.tolist() == tl


# -- the controller across switches -------------------------------------------------------------------------
def check_schedule(s: Schedule, forces: np.ndarray, variant: str = "cP") -> int:
    """Step a one-joint controller through ``forces``; check every property at every step; return the switches."""
    c = AdmittanceController(s, variant)
    q1 = v1 = a1 = 0.0
    prev = 0
    switches = 0
    jmax = max(p.J for p in s.sets)
    for f in forces:
        q = c.step([f], [0.0])[0]
        k_set = int(c.active_set[0])
        p = s.sets[k_set]
        lo, hi, Jb, Jt, tol = bounds(p, v1, a1, variant)
        v, a, j = c.velocity[0], c.acceleration[0], c.jerk[0]
        assert np.isfinite(q)
        assert lo <= hi + tol, "L_k must never be empty, across a switch too"
        assert lo - tol <= j <= hi + tol, "j_k must lie in the active set's L_k"
        assert Jb - tol <= j <= Jt + tol, "j_k must lie in the active set's jerk interval (28i, 28j)"
        assert abs(a - a1) <= T * jmax * (1 + 1e-9), "a is continuous: one step changes it by at most T J"
        assert abs(v - v1) <= T * p.A * (1 + 1e-9) + 1e-12, "v is continuous: one step changes it by at most T A"
        assert abs(q - q1 - T * v) <= 1e-12 * max(1.0, abs(q)), "q_k = q_{k-1} + T v_k"
        assert abs(a) <= p.A * (1 + 1e-12) + 1e-12 and abs(v + p.P * a) <= p.V * (1 + 1e-12) + 1e-12
        switches += k_set != prev
        prev, q1, v1, a1 = k_set, q, v, a
    return switches


@settings(max_examples=60)
@given(s=valid_schedules(), forces=force_sequences(max_len=3000), variant=st.sampled_from(["cP", "cN"]))
def test_limits_hold_and_state_is_continuous_across_switches(s, forces, variant):
    check_schedule(s, forces, variant)


def test_random_sequences_do_switch():
    # the property test above means something only if switches happen: a band of |f| crossing the levels
    rng = np.random.default_rng(3)
    s = Schedule((FREE, P0), threshold_on=2.0, threshold_off=1.0, dwell=10)
    forces = 3.0 * np.sin(np.arange(4000) * 0.01) + rng.normal(0, 0.3, 4000)
    assert check_schedule(s, forces) >= 20


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_a_switch_at_the_worst_moment_gives_no_jump(sign):
    # set 0 (J = 1500) drives a to its limit A; then |f| crosses threshold_on and the contact set (J = 300:
    # tighter) takes over while a = A; its L_k is not empty and the next a is within T J_contact of the last
    s = Schedule((FREE, P0), threshold_on=50.0, threshold_off=45.0)
    c = AdmittanceController(s)
    for _ in range(40):
        c.step([sign * 40.0], [0.0])
    a1, v1 = c.acceleration[0], c.velocity[0]
    assert c.active_set[0] == 0 and a1 == pytest.approx(sign * P0.A, rel=1e-12)
    for _ in range(50):
        c.step([sign * 60.0], [0.0])
        a, v = c.acceleration[0], c.velocity[0]
        lo, hi, *_, tol = bounds(P0, v1, a1)
        assert c.active_set[0] == 1 and lo <= hi + tol
        assert abs(a - a1) <= T * P0.J * (1 + 1e-12)
        assert abs(a) <= P0.A * (1 + 1e-12)
        a1, v1 = a, v
    # and the other way: the contact set at a = A hands back to the responsive set as |f| falls
    for _ in range(3):
        c.step([-sign * 60.0], [0.0])  # reverse the push: a leaves its limit, still in set 1
    c.step([0.0], [0.0])
    assert c.active_set[0] == 0


def test_the_worst_moment_at_the_velocity_limit():
    # a and v at their limits in set 0; the contact set with its smaller J must still bring v + P a inside V
    s = Schedule((FREE, P0), threshold_on=50.0, threshold_off=45.0)
    forces = np.concatenate([np.full(1500, 40.0), np.full(500, 60.0), np.full(1500, -40.0), np.full(500, -60.0)])
    assert check_schedule(s, forces) == 3


@settings(max_examples=30)
@given(p=valid_params(), forces=force_sequences(max_len=2000), variant=st.sampled_from(["cP", "cN", "linear"]),
       dwell=st.integers(0, 20), lo=st.floats(0.0, 10.0))  # fmt: skip
def test_identical_sets_reproduce_the_plain_controller_bit_for_bit(p, forces, variant, dwell, lo):
    s = Schedule((p, p, p), threshold_on=(lo + 1.0, lo + 3.0), threshold_off=(lo, lo + 2.0), dwell=dwell)
    plain, sched = AdmittanceController(p, variant), AdmittanceController(s, variant)
    for f in forces:
        assert sched.step([f], [0.1]).tolist() == plain.step([f], [0.1]).tolist()
    assert sched.jerk.tolist() == plain.jerk.tolist() and sched.acceleration.tolist() == plain.acceleration.tolist()
    bp, bs = BatchAdmittanceController(p, variant, 2, 3), BatchAdmittanceController(s, variant, 2, 3)
    fb = np.stack([forces, -0.5 * forces], axis=1)
    for f in fb[:500]:
        assert bs.step(np.broadcast_to(f, (3, 2)), 0.1).tolist() == bp.step(np.broadcast_to(f, (3, 2)), 0.1).tolist()


@pytest.mark.parametrize("variant", ["cP", "cN", "linear"])
def test_batch_with_schedules_is_the_single_form_bit_for_bit(variant):
    rng = np.random.default_rng(1)
    n, b = 3, 5
    s2 = Schedule((FREE, P0), threshold_on=[2.0, 3.0, 4.0], threshold_off=[1.0, 1.5, 2.0], dwell=7)
    s3 = Schedule((FREE, P0.replace(J=600.0, Js=900.0), P0), threshold_on=(2.0, 6.0), threshold_off=(1.0, 5.0))
    robots = [s2, P0, s3, FREE, s2]  # a plain set and schedules of 2 and 3 sets in one batch
    batch = BatchAdmittanceController(robots, variant, n, b)
    singles = [AdmittanceController(r, variant, n) for r in robots]
    forces = 4.0 * np.sin(np.arange(1500)[:, None, None] * rng.uniform(0.002, 0.05, (1, b, n)))
    forces += rng.normal(0, 0.5, forces.shape)
    for fk in forces:
        qb = batch.step(fk, np.zeros((b, n)))
        for r, c in enumerate(singles):
            assert c.step(fk[r], np.zeros(n)).tolist() == qb[r].tolist()
            assert c.active_set.tolist() == batch.active_set[r].tolist()
    assert batch.active_set.max() >= 1
    # reset one robot: its schedule state restarts at set 0 with the dwell elapsed
    batch.reset(np.zeros((b, n)), np.zeros((b, n)), index=0)
    singles[0].reset(np.zeros(n), np.zeros(n))
    assert batch.active_set[0].tolist() == [0, 0, 0]
    for fk in forces[:300]:
        qb = batch.step(fk, np.zeros((b, n)))
        for r, c in enumerate(singles):
            assert c.step(fk[r], np.zeros(n)).tolist() == qb[r].tolist()


def test_batch_set_params_to_a_schedule_for_some_robots():
    b = BatchAdmittanceController(P0, "cP", 1, 3)
    s = Schedule((FREE, P0), threshold_on=2.0, threshold_off=1.0)
    b.set_params(s, index=[1])
    ref = [AdmittanceController(P0), AdmittanceController(s), AdmittanceController(P0)]
    for f in (0.5, 3.0, 3.0, 0.2, 5.0):
        q = b.step(np.full((3, 1), f), np.zeros((3, 1)))
        assert [r.step([f], [0.0])[0] for r in ref] == q[:, 0].tolist()
    assert b.active_set[:, 0].tolist() == [0, 1, 0]


def test_batch_given_a_schedule_with_fewer_sets_stays_in_its_last_set():
    mid = P0.replace(J=800.0, Js=1600.0, Jy=60.0, H=500.0)
    three = Schedule((FREE, mid, P0), threshold_on=(2.0, 4.0), threshold_off=(1.0, 3.0), dwell=0)
    b = BatchAdmittanceController(three, "cP", 1, 2)
    for _ in range(3):
        b.step(np.full((2, 1), 10.0), np.zeros((2, 1)))
    assert b.active_set[:, 0].tolist() == [2, 2]
    two = Schedule((FREE, P0), threshold_on=2.0, threshold_off=1.0, dwell=0)
    b.set_params(two)  # robots in set 2 of 3: now in set 1, the last of two
    assert b.active_set[:, 0].tolist() == [1, 1]
    b.set_params(P0)
    b.set_params(two, index=[0])
    assert b.active_set[:, 0].tolist() == [1, 0]
    q = b.step(np.full((2, 1), 10.0), np.zeros((2, 1)))
    assert np.isfinite(q).all()


def test_the_single_controller_keeps_a_bounded_number_of_compiled_steps():
    from admitgym.control.admittance import MAX_COMPILED_STEPS

    sets = tuple(P0.replace(J=300.0 + 50 * k, Js=600.0 + 100 * k) for k in range(4))
    s = Schedule(sets, threshold_on=(1.0, 2.0, 3.0), threshold_off=(0.5, 1.5, 2.5), dwell=0)
    c = AdmittanceController(s, n_joints=6)
    rng = np.random.default_rng(0)
    for _ in range(3000):  # 4^6 = 4096 combinations of active sets
        c.step(rng.uniform(0, 4, 6), np.zeros(6))
    assert len(c._steps) <= MAX_COMPILED_STEPS


def test_non_finite_force_keeps_the_schedule_state():
    s = Schedule((FREE, P0), threshold_on=2.0, threshold_off=1.0, dwell=5)
    c = AdmittanceController(s)
    c.step([3.0], [0.0])
    before = [x.tolist() for x in c.schedule_state]
    with pytest.raises(ValueError, match="non-finite"):
        c.step([np.nan], [0.0])
    assert [x.tolist() for x in c.schedule_state] == before == [[1], [0]]


def test_a_scheduled_controller_pickles_with_its_state():
    import pickle

    s = Schedule((FREE, P0), threshold_on=2.0, threshold_off=1.0, dwell=5)
    c = AdmittanceController(s)
    for f in (3.0, 0.0, 0.0):
        c.step([f], [0.0])
    d = pickle.loads(pickle.dumps(c))
    for f in (0.0, 0.0, 0.0, 3.0, 0.5):
        assert d.step([f], [0.0]).tolist() == c.step([f], [0.0]).tolist()
        assert d.active_set.tolist() == c.active_set.tolist()
