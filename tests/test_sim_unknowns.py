"""The unknowns' parameter space: ranges, distributions, the physics-step grid, reproducible draws."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from admitgym.errors import ConfigError
from admitgym.sim.scenario import load_scenario, make_scenario
from admitgym.sim.unknowns import DEFAULT_ENSEMBLE, Parameter, Unknowns, load_unknowns


def test_the_shipped_config_loads_with_a_source_for_every_parameter():
    u = load_unknowns(DEFAULT_ENSEMBLE)
    assert "servo.dead_time" in u.labels and "robot.frictionloss[0]" in u.labels and "robot.armature*" in u.labels
    assert all(p.source and p.lo <= p.hi for p in u.parameters)


@pytest.mark.parametrize("sampling", ["latin-hypercube", "random"])
def test_draws_stay_in_range_on_the_physics_grid_and_repeat_for_a_seed(sampling):
    u = load_unknowns()
    space = Unknowns(u.parameters, sampling)
    _, a = space.draw(64, 7)
    _, b = space.draw(64, 7)
    _, c = space.draw(64, 8)
    assert a == b and a != c
    step = make_scenario().get("physics.timestep")
    for v in a:
        for p in space.parameters:
            assert p.lo - 1e-12 <= v[p.label] <= p.hi + 1e-12
        n = v["servo.dead_time"] / step
        assert abs(n - round(n)) < 1e-9


def test_latin_hypercube_puts_one_draw_in_each_stratum():
    space = load_unknowns()
    u, values = space.draw(40, 3)
    for j, p in enumerate(space.parameters):
        assert sorted(np.floor(u[:, j] * 40).astype(int)) == list(range(40))
        if p.multiple_of is None:  # the value maps back to its u through the distribution's CDF
            assert np.allclose([p.unit(v[p.label]) for v in values], u[:, j])


def test_a_dead_time_grid_is_uniform_over_its_multiples():
    p = Parameter("servo.dead_time", 0.004, 0.008, "uniform", "physics.timestep")
    space = Unknowns((p,))
    _, values = space.draw(90, 0)  # 9 multiples of 0.5 ms in [4, 8] ms, 10 strata each
    counts = {}
    for v in values:
        counts[round(v[p.label] * 1e4)] = counts.get(round(v[p.label] * 1e4), 0) + 1
    assert counts == {k: 10 for k in range(40, 81, 5)}


def test_log_uniform_is_uniform_in_the_log():
    p = Parameter("world.pole_stiffness", 3e4, 5e5, "log-uniform")
    assert math.isclose(p.value(0.5), math.sqrt(3e4 * 5e5))
    _, values = Unknowns((p,), "random").draw(2000, 1)
    x = np.log([v[p.label] for v in values])
    lo, hi = math.log(3e4), math.log(5e5)
    assert stats.kstest((x - lo) / (hi - lo), "uniform").pvalue > 1e-3
    assert stats.kstest([v[p.label] for v in values], stats.uniform(3e4, 5e5 - 3e4).cdf).pvalue < 1e-6


def test_per_joint_and_scale_parameters_become_scenario_overrides():
    space = Unknowns((
        Parameter("robot.frictionloss", 0.5, 5.0, joint=0),
        Parameter("robot.armature", 0.5, 2.0, "log-uniform", scale=True),
        Parameter("world.pole_stiffness", 3e4, 5e5),
    ))  # fmt: skip
    sc = load_scenario("contact")
    ov = space.overrides({"robot.frictionloss[0]": 2.0, "robot.armature*": 2.0, "world.pole_stiffness": 1e5}, sc)
    assert ov["robot.frictionloss"] == [2.0, *sc.get("robot.frictionloss")[1:]]
    assert ov["robot.armature"] == [2.0 * a for a in sc.get("robot.armature")]
    sc2 = sc.with_overrides(ov)
    assert sc2.get("world.pole_stiffness") == 1e5 and sc2.get("robot.frictionloss")[0] == 2.0


def test_fixed_keys_are_not_drawn():
    u = load_unknowns().without(["servo.dead_time", "robot.frictionloss"])
    assert "servo.dead_time" not in u.labels and "robot.frictionloss[0]" not in u.labels
    assert "robot.armature*" in u.labels
    assert "servo.pd_frequency_hz" not in load_unknowns().without(["servo.bandwidth_hz"]).labels  # its former name
    assert all(p.calibrate for p in load_unknowns().fitted().parameters)


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("{key: servo.dead_tim, range: [0, 1]}", "not a scenario key"),
        ("{key: world.pole_stiffness, range: [2, 1]}", "lo <= hi"),
        ("{key: world.pole_stiffness, range: [0, 1], distribution: log-uniform}", "lo > 0"),
        ("{key: world.pole_stiffness, range: [1, 2], distribution: normal}", "distribution"),
        ("{key: world.pole_stiffness, range: [1, 2], joint: 0}", "per-joint"),
        ("{key: servo.dead_time, range: [0.0041, 0.0044], multiple_of: physics.timestep}", "no multiple"),
        ("{key: servo.dead_time, range: [0, 1], colour: red}", "unknown field"),
    ],
)
def test_bad_entries_name_the_problem(tmp_path, entry, message):
    path = tmp_path / "e.yaml"
    path.write_text(f"schema_version: 1\nkind: twin-ensemble\nparameters:\n  - {entry}\n")
    with pytest.raises(ConfigError, match=message):
        load_unknowns(path)
