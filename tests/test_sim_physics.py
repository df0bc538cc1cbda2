"""The twin's physics against its own laws: the impedance the end effector feels at the pole and in the hand,
joint friction in the motor torque, energy in the two-mass joint, the dead time on a step, the servo's -3 dB
bandwidth. None of these asserts an outcome of the paper's experiments."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from admitgym.sim.identification import (
    interface_impedance,
    lockin,
    velocity_bandwidth,
    velocity_response,
    velocity_step,
)
from admitgym.sim.scenario import load_scenario
from admitgym.sim.twin import Twin
from admitgym.sim.world import pole_mode

FREQS = [1.0, 2.0, 5.0, 10.0, 15.0, 20.0]


def test_lockin_recovers_amplitude_and_phase():
    t = np.arange(0, 2, 0.002)
    x = 0.3 * np.cos(2 * np.pi * 7 * t + 0.4) + 1.0 + 0.1 * t
    X = lockin(x, t, 7.0)
    assert abs(X) == pytest.approx(0.3, rel=1e-6) and np.angle(X) == pytest.approx(0.4, abs=1e-6)


@pytest.mark.parametrize(("k", "c", "m"), [(1.0e5, 4.0, 0.09), (3.0e4, 20.0, 0.2), (3.0e5, 10.0, 0.06)])
def test_pole_impedance_is_the_stated_spring_damper_and_modal_mass(k, c, m):
    sc = load_scenario("contact", [f"world.pole_stiffness={k}", f"world.pole_damping={c}", f"world.pole_mass={m}"])
    Z = interface_impedance(sc, FREQS)
    w = 2 * np.pi * np.asarray(FREQS)
    expected = k + 1j * w * c - w**2 * m
    ratio = Z / expected
    assert np.all(np.abs(ratio) < 1.5) and np.all(np.abs(ratio) > 1 / 1.5), np.abs(ratio)
    assert np.all(np.abs(np.degrees(np.angle(ratio))) < 30.0), np.degrees(np.angle(ratio))


def test_hand_impedance_is_the_palm_in_series_with_the_arm_and_its_mass():
    sc = load_scenario("hand")
    h = sc.config["world"]["hand"]
    Z = interface_impedance(sc, FREQS, where="hand")
    w = 2 * np.pi * np.asarray(FREQS)
    palm = h["palm_stiffness"] + 1j * w * h["palm_damping"]
    arm = h["grasp_stiffness"] + 1j * w * h["grasp_damping"] - w**2 * h["mass"]
    expected = 1 / (1 / palm + 1 / arm)
    ratio = Z / expected
    assert np.all(np.abs(ratio) < 1.5) and np.all(np.abs(ratio) > 1 / 1.5), np.abs(ratio)
    assert np.all(np.abs(np.degrees(np.angle(ratio))) < 30.0), np.degrees(np.angle(ratio))


def test_hand_parameters_are_in_the_published_human_arm_ranges():
    for name in ("hand", "circle"):
        h = load_scenario(name).config["world"]["hand"]
        assert 1.0 <= h["mass"] <= 3.0
        for k in ("stiffness", "grasp_stiffness"):
            assert 100.0 <= h[k] <= 5000.0, (name, k)
        for c in ("damping", "grasp_damping"):
            assert 5.0 <= h[c] <= 100.0, (name, c)


def test_cantilever_mode_of_the_paper_pole():
    mode = pole_mode(0.0125, 0.3)  # 25 mm aluminium rod touched 0.3 m above its clamp
    assert mode["stiffness"] == pytest.approx(3 * 69e9 * math.pi * 0.0125**4 / 4 / 0.3**3)
    assert mode["modal_mass"] == pytest.approx(33 / 140 * 2700 * math.pi * 0.0125**2 * 0.3)
    assert 150 < mode["frequency_hz"] < 250


def _steady_torque(v0: float, over: list[str]) -> float:
    """Mean motor torque of joint 0 moving at a constant speedJ v0 (free space; joint 0's axis is vertical)."""
    twin = Twin(load_scenario("contact", ["world.pole=false", "sensor.current_noise=0", "servo.dead_time=0", *over]))
    v = np.zeros(6)
    v[0] = v0
    taus = []
    for k in range(400):
        twin.tick(v, 40.0)
        if k >= 200:
            taus.append(twin.motor_torque[0])
    return float(np.mean(taus))


@pytest.mark.parametrize("rigid", [False, True])
def test_coulomb_and_viscous_friction_are_carried_by_the_motor_torque(rigid):
    over = ["robot.frictionloss=[3.0, 2, 1, 0.4, 0.4, 0.4]", "robot.damping=[1.5, 2, 1, 0.3, 0.3, 0.3]"]
    if rigid:
        over.append("robot.gear_stiffness=0")
    half = {}
    for v0 in (0.1, 0.3):
        half[v0] = 0.5 * (_steady_torque(v0, over) - _steady_torque(-v0, over))  # odd part: friction
    viscous = (half[0.3] - half[0.1]) / 0.2
    coulomb = half[0.1] - viscous * 0.1
    assert viscous == pytest.approx(1.5, rel=0.1)
    assert coulomb == pytest.approx(3.0, rel=0.05)


def _free_two_mass(gear_damping: float) -> tuple[np.ndarray, Twin]:
    over = ["world.pole=false", "robot.frictionloss=0", "robot.damping=0", f"robot.gear_damping={gear_damping}"]
    twin = Twin(load_scenario("contact", over))
    m, d = twin.model, twin.data
    m.opt.gravity[:] = 0
    m.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_ENERGY)
    m.actuator_gainprm[:, 0] = 0
    m.actuator_biasprm[:, :3] = 0
    twin.reset()
    d.qpos[twin._motor_qpos[0]] += 0.01  # wind the gear of joint 0 by 10 mrad
    mujoco.mj_forward(m, d)
    energy = [d.energy.sum()]
    for _ in range(500):
        mujoco.mj_step(m, d, 4)
        energy.append(d.energy.sum())
    return np.asarray(energy), twin


def test_gear_spring_conserves_energy_and_its_damping_dissipates_it():
    e, twin = _free_two_mass(0.0)
    k = twin.model.tendon_stiffness[0]
    assert e[0] == pytest.approx(0.5 * k * 0.01**2, rel=0.05)  # the wound gear's spring energy
    # semi-implicit Euler: the energy of a stiff mode oscillates within a bounded band and does not drift
    assert np.max(np.abs(e - e[0])) < 0.15 * e[0]
    assert np.mean(e[-100:]) == pytest.approx(np.mean(e[:100]), rel=0.02)
    e, _ = _free_two_mass(5.0)
    assert e[-1] < 0.2 * e[0]
    assert np.all(np.diff(e) < 1e-9 * e[0])


def test_rotor_and_link_are_distinct_degrees_of_freedom_behind_the_gear():
    twin = Twin(load_scenario("contact", ["world.pole=false", "sensor.current_noise=0"]))
    v = np.zeros(6)
    v[0] = 0.2
    for _ in range(100):
        twin.tick(v, 5.0)  # accelerating at 5 rad/s^2: the gear winds up by about J_link a / K
    wind = twin.motor_q[0] - twin.q[0]
    assert wind != 0.0 and abs(wind) < 1e-3
    rigid = Twin(load_scenario("contact", ["world.pole=false", "robot.gear_stiffness=0"]))
    assert np.array_equal(rigid.motor_q, rigid.q)


@pytest.mark.parametrize("dead_time", [0.0, 0.004, 0.006, 0.0085])
def test_dead_time_measured_on_a_step_is_the_configured_one(dead_time):
    s = velocity_step(load_scenario("contact", [f"servo.dead_time={dead_time}"]), v_step=0.1, accel=10.0)
    # read at the end of each tick: a command that arrives part-way through tick k shows at the end of tick k
    assert s["dead_time"] == pytest.approx(math.floor(dead_time / 0.002 + 1e-9) * 0.002, abs=1e-12)
    assert s["ramp_slope"] == pytest.approx(10.0, rel=1e-6)


def test_velocity_bandwidth_is_the_3db_point_of_the_pd_loop():
    over = ["servo.dead_time=0", "robot.gear_stiffness=0", "robot.frictionloss=0", "robot.damping=0",
            "servo.pd_frequency_hz=20"]  # fmt: skip
    sc = load_scenario("contact", over)
    bw = velocity_bandwidth(sc)
    twin = Twin(sc)
    J, kp, kv = twin.joint_inertia[0], twin.kp[0], twin.kv[0]
    f = np.geomspace(1, 200, 4000)
    s = 2j * np.pi * f
    H = np.abs((kv * s + kp) / (J * s**2 + kv * s + kp))
    analytic = f[np.flatnonzero(H < H[0] / math.sqrt(2))[0]]
    assert bw == pytest.approx(analytic, rel=0.15)
    assert bw > 20.0  # with the velocity feed-forward the -3 dB point lies above the PD's natural frequency
    ref = abs(velocity_response(sc, [1.0])[0])
    assert abs(velocity_response(sc, [bw])[0]) / ref == pytest.approx(1 / math.sqrt(2), rel=0.03)


def test_a_gear_mode_faster_than_the_physics_step_resolves_is_refused_naming_the_joint():
    from admitgym.errors import ConfigError

    with pytest.raises(ConfigError, match=r"robot.gear_stiffness\[3\].*joint 3"):
        Twin(load_scenario("contact", ["robot.gear_stiffness=[2e4, 2e4, 1e4, 1e6, 0, 0]"]))
    twin = Twin(load_scenario("contact"))
    assert set(twin.gear_mode_hz) == {0, 1, 2, 3}  # the wrists 2 and 3 are rigid by default
    assert all(2 * math.pi * f * 0.0005 <= 0.7 for f in twin.gear_mode_hz.values())


def test_a_pole_mode_the_step_cannot_resolve_gets_the_smallest_resolvable_modal_mass():
    slow = Twin(load_scenario("contact", ["world.pole_stiffness=1e5", "world.pole_mass=0.09"])).pole_info
    assert slow["modal_mass"] == pytest.approx(0.09) and not slow["modal_mass_raised"]
    fast = Twin(load_scenario("contact", ["world.pole_stiffness=5e5", "world.pole_mass=0.05"])).pole_info
    assert fast["modal_mass_raised"]
    assert 2 * math.pi * fast["mode_hz"] * 0.0005 == pytest.approx(0.7)
    assert fast["modal_mass"] * (2 * math.pi * 20) ** 2 < 0.05 * 5e5  # under 5 % of k at 20 Hz


def test_pole_modal_mass_and_damping_show_in_the_impedance_of_a_soft_pole():
    # a soft, heavy pole (mode at 61 Hz) swept to 40 Hz: w^2 m reaches 42 % of k, so the test sees the mass
    k, c, m = 3.0e4, 20.0, 0.2
    freqs = [5.0, 10.0, 20.0, 30.0, 40.0]
    sc = load_scenario("contact", [f"world.pole_stiffness={k}", f"world.pole_damping={c}", f"world.pole_mass={m}"])
    Z = interface_impedance(sc, freqs, amplitude_m=5e-5)
    w = 2 * np.pi * np.asarray(freqs)
    dynamic = 1j * w * c - w**2 * m  # Z - k of the stated mode
    ratio = (Z - k) / dynamic
    assert np.all(np.abs(np.abs(ratio[2:]) - 1.0) < 0.15), np.abs(ratio)
    assert np.all(np.abs(np.degrees(np.angle(ratio[2:]))) < 15.0), np.degrees(np.angle(ratio))
