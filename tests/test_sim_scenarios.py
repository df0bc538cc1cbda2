"""Scenario loading and overrides, and the paper's phenomenon in the twin with default settings."""

import functools

import numpy as np
import pytest

from admitgym.errors import ConfigError
from admitgym.sim import load_scenario, run_scenario
from admitgym.sim.metrics import evaluate_rollout, table_stats


@functools.cache
def _stats(name: str, variant: str, *overrides: str) -> dict:
    r = run_scenario(load_scenario(name, list(overrides)), None, variant)
    return {**table_stats(r), **evaluate_rollout(r), "rollout": r}


@pytest.mark.parametrize("name", ["contact", "hand", "circle"])
def test_shipped_scenarios_load(name):
    sc = load_scenario(name)
    assert sc.name == name
    assert sc.get("servo.dead_time") == 0.006 and sc.get("servo.accel_limit") == 5.0


def test_paper_numbers_in_the_scenarios():
    c = load_scenario("contact")
    assert c.get("controller.pd_start") == -2.67 and c.get("controller.pd_rate") == -0.01
    assert c.get("sensor.dead_zone")[0] == 6.0 and c.get("world.pole")
    assert load_scenario("hand").get("sensor.dead_zone")[0] == 28.0
    circle = load_scenario("circle")
    assert circle.get("sensor.dead_zone") == [4.0, 6.0, 3.0, 1.0, 0.5, 0.4]
    assert circle.get("controller.K") == 0.0 and circle.get("duration") == 13.0


def test_overrides_as_list_or_mapping():
    sc = load_scenario("contact", ["servo.dead_time=0.012", "seed=3", "world.pole_stiffness=2e4"])
    assert sc.get("servo.dead_time") == 0.012 and sc.get("seed") == 3 and sc.get("world.pole_stiffness") == 2e4
    sc = load_scenario("contact", {"servo.bandwidth_hz": "30", "sensor.current_noise": 0.0})
    assert sc.get("servo.bandwidth_hz") == 30.0 and sc.get("sensor.current_noise") == 0.0
    sc = load_scenario("circle", ["sensor.dead_zone=2"])
    assert sc.get("sensor.dead_zone") == [2.0] * 6
    # a mapping of the command line's strings (evaluate --set), a per-joint key included
    sc = load_scenario("hand", {"sensor.dead_zone": "6"})
    assert sc.get("sensor.dead_zone") == [6.0] * 6
    sc = load_scenario("hand", {"sensor.dead_zone": "[1, 2, 3, 4, 5, 6.5]"})
    assert sc.get("sensor.dead_zone") == [1.0, 2.0, 3.0, 4.0, 5.0, 6.5]
    with pytest.raises(ConfigError, match=r"sensor\.dead_zone: expected a number or a list of 6 numbers"):
        load_scenario("hand", {"sensor.dead_zone": "[1, 2]"})


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("servo.dead_tme=0.006", "servo.dead_tme"),
        ("servo.dead_time=abc", "servo.dead_time"),
        ("servo.dead_time=0.0052", "servo.dead_time"),
        ("servo.accel_limit=50", "servo.accel_limit"),
        ("world.pole_stiffness=-1", "world.pole_stiffness"),
        ("sensor.current_noise=[1, 2]", "sensor.current_noise"),
        ("seed=1.5", "seed"),
        ("robot.q0=[1, 2]", "robot.q0"),
    ],
)
def test_bad_override_names_the_key(override, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_scenario("contact", [override])


def test_unknown_scenario():
    with pytest.raises(ConfigError, match="no such scenario"):
        load_scenario("nope")


def test_contact_steady_torque_is_about_the_dead_zone():
    r = _stats("contact", "cP")["rollout"]
    late = r.t > 3.0
    # F + K |p_d - p_wall|: 6 Nm plus at most 0.025 Nm; the motor pushes towards -q
    assert np.mean(r.f_c[late, 0]) == pytest.approx(-6.0, abs=0.6)


def test_circle_the_hand_takes_the_arm_round():
    # mechanism, not outcome: the hand's circle drives the six admittances (cN, whose jerk limit does not
    # depend on the acceleration)
    for st in (_stats("circle", "cN"),):
        r = st["rollout"]
        ok = ~np.isnan(r.anchor[:, 0])
        dist = np.linalg.norm(r.ee[ok] - r.anchor[ok], axis=1)
        assert np.mean(dist) < 0.25 * r.settings["world.hand.circle_radius"]
        span = np.ptp(r.ee[:, :2], axis=0)
        assert np.all(span > 1.6 * r.settings["world.hand.circle_radius"])  # went round: ~2 R wide


def test_short_runs_and_seeds():
    a = _stats("contact", "cP", "duration=0.5")["rollout"]
    assert len(a.t) == 250
    b = run_scenario(load_scenario("contact", ["duration=0.5"]), None, "cP", seed=1)
    c = run_scenario(load_scenario("contact", ["duration=0.5"]), None, "cP", seed=1)
    assert np.array_equal(b.f_c, c.f_c) and not np.array_equal(a.f_c, b.f_c)
