"""The batched twin gives, robot by robot, the rollout run_scenario gives (bit for bit)."""

import dataclasses

import numpy as np
import pytest

from admitgym.control.params import LimiterParams
from admitgym.sim import Twin, load_scenario, run_scenario
from admitgym.sim.batch import run_batch

P = LimiterParams.paper()
P2 = P.replace(J=400.0, Js=2000.0, Jy=100.0)

# contact, hand and circle; cN and cP; dead times 4.5, 5.5 (fractional: 11 physics steps), 6 and 8 ms; noise on
# and off; different durations, so robots leave the batch at different ticks
MIXED = [
    ("contact", {"duration": 2.0, "servo.dead_time": 0.0055}, P, "cN", 3),
    ("contact", {"duration": 1.9, "world.pole_stiffness": 3e5, "servo.pd_frequency_hz": 35.0}, P2, "cP", 4),
    ("hand", {"duration": 2.6, "sensor.current_noise": 0.05}, P, "cP", 1),
    ("hand", {"duration": 2.3, "servo.dead_time": 0.0045, "sensor.current_noise": 0.0}, P2, "cN", 1),
    ("circle", {"duration": 0.8}, P, "cP", 2),
    ("circle", {"duration": 0.6, "servo.dead_time": 0.008}, P, "cN", 5),
    ("contact", {"duration": 1.0, "servo.dead_time": 0.0}, P, "linear", 0),
]


def assert_same(a, b):
    da, db = dataclasses.asdict(a), dataclasses.asdict(b)
    assert da.keys() == db.keys()
    for k, va in da.items():
        vb = db[k]
        if isinstance(va, np.ndarray):
            assert va.shape == vb.shape and va.dtype == vb.dtype, k
            assert np.array_equal(va, vb, equal_nan=True), k
        else:
            assert va == vb, k


@pytest.mark.parametrize("max_batch", [32, 3])  # one lockstep chunk, or several
def test_a_mixed_batch_equals_single_rollouts_bit_for_bit(max_batch):
    scs = [load_scenario(name, ov) for name, ov, *_ in MIXED]
    batch = run_batch(scs, [c[2] for c in MIXED], [c[3] for c in MIXED], [c[4] for c in MIXED], max_batch=max_batch)
    assert len(batch) == len(MIXED)
    for sc, (_, _, p, v, seed), b in zip(scs, MIXED, batch):
        assert_same(run_scenario(sc, p, v, seed), b)
    assert batch[0].contact.any() and batch[1].contact.any()  # the contact robots did reach the pole
    assert np.abs(batch[2].f).max() > 0  # the hand pushed past the dead zone


def test_shared_arguments_and_reused_twins():
    sc = load_scenario("contact", {"duration": 1.7})
    twins = [Twin(sc), Twin(sc)]
    first = run_batch([sc, sc], P, ["cP", "cN"], [0, 1], twins=twins)
    again = run_batch([sc, sc], P, ["cP", "cN"], [0, 1], twins=twins)  # the twins are reset, not rebuilt
    for a, b, (v, s) in zip(first, again, [("cP", 0), ("cN", 1)]):
        assert_same(a, b)
        assert_same(run_scenario(sc, P, v, s), a)


def test_argument_errors():
    sc = load_scenario("contact", {"duration": 0.1})
    assert run_batch([]) == []
    with pytest.raises(ValueError, match="seeds"):
        run_batch([sc, sc], seeds=[1, 2, 3])
    with pytest.raises(ValueError, match="variant"):
        run_batch([sc], variants="cX")
    tw = Twin(sc)
    with pytest.raises(ValueError, match="own twin"):
        run_batch([sc, sc], twins=[tw, tw])


def test_scheduled_robots_in_a_batch_equal_single_rollouts_with_their_active_sets():
    from admitgym.control.schedule import Schedule

    free = P.replace(J=1000.0, Js=2000.0, Jy=100.0, H=200.0)
    sched = Schedule((free, P), threshold_on=0.5, threshold_off=0.2, dwell=20)
    scs = [load_scenario("contact", {"duration": 2.0}), load_scenario("hand", {"duration": 2.6}),
           load_scenario("contact", {"duration": 1.8, "servo.dead_time": 0.0045})]  # fmt: skip
    plist, seeds = [sched, sched, P], [0, 1, 2]
    batch = run_batch(scs, plist, "cP", seeds)
    for sc, p, s, b in zip(scs, plist, seeds, batch):
        assert_same(run_scenario(sc, p, "cP", s), b)
    assert batch[2].active_set is None and max(int(b.active_set.max()) for b in batch[:2]) == 1  # a switch ran
