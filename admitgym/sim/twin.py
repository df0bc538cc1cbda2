"""The twin: the UR3e as ur_rtde sees it, one 2 ms control tick at a time.

``tick(v, accel)`` is speedJ(v, accel) followed by one waitPeriod: the command goes through the dead time and
the A* ramp (:mod:`admitgym.sim.servo`), the PD with gravity feed-forward runs inside MuJoCo's substeps
(tau = kp (q_r - q_m) + kv (v_r - qd_m) on the motor side q_m (the rotor of a two-mass joint, the link of a
rigid one), clamped at the torque caps by the joint's ``actuatorfrcrange``; q_r integrates v_r continuously
in MuJoCo's integrator actuator, so the target does not jump by v_r T at each tick (a staircase target would
put a torque ripple of kp v_r T / 2, about 5 Nm at 0.3 rad/s, into the sampled current),
plus MuJoCo's gravity compensation on the link), and the readings (actual_q and actual_qd of the link,
actual_current, target_qd, ...) are those at the end of the tick. Joint friction (Coulomb ``robot.frictionloss``,
viscous ``robot.damping``) acts where the motor is, so the current carries it; the gear's compliance
(``robot.gear_stiffness``, ``robot.gear_damping``) sits between the rotor and the link (:mod:`admitgym.sim.model`).

PD gains: kp = I w^2, kv = 2 zeta I w with w = 2 pi ``servo.pd_frequency_hz`` (the PD's natural frequency, not
the servo's -3 dB bandwidth, which :func:`admitgym.sim.servo.measure_bandwidth` measures) and I the joint's
inertia (link plus rotor armature, from the joint-space inertia matrix) at the initial pose.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from admitgym.errors import ConfigError
from admitgym.sim.model import JOINT_NAMES, MAX_MODE_W_DT, load_model
from admitgym.sim.scenario import Scenario, make_scenario
from admitgym.sim.servo import ACCEL_RANGE, ServoParams, SpeedJServo, pd_frequency, pd_gains
from admitgym.sim.world import Hand, ee_point, place_pole, rotation_vector9

_ZERO3 = (0.0, 0.0, 0.0)


@functools.lru_cache(maxsize=16)
def _base_model(pole: bool, hand: bool, flexible: tuple[bool, ...], timestep: float) -> mujoco.MjModel:
    # the structure only: gear stiffness 1 marks a two-mass joint; the twin sets the values
    return load_model(pole=pole, hand=hand, gear_stiffness=[1.0 if f else 0.0 for f in flexible], timestep=timestep)


def _as_scenario(scenario: Scenario | Mapping[str, Any] | None) -> Scenario:
    if scenario is None:
        return make_scenario()
    if isinstance(scenario, Scenario):
        return scenario
    return make_scenario(scenario)


class Twin:
    """The digital twin of one UR3e with its speedJ servo, built from a scenario (or the defaults).

    Readings after each :meth:`tick`: ``time`` (s), ``q`` (rad), ``qd`` (rad/s), ``current`` (A, with noise),
    ``target_qd`` (v_r, rad/s), ``motor_torque`` (Nm), ``gravity`` (f_g at the measured q, Nm),
    ``in_contact``, ``ee_pos`` (m), ``hand_force`` (N), ``saturated`` (bool per joint: at the torque cap).
    """

    def __init__(self, scenario: Scenario | Mapping[str, Any] | None = None, seed: int | None = None) -> None:
        self.scenario = _as_scenario(scenario)
        cfg = self.scenario.config
        self.cfg = cfg
        r, s, w = cfg["robot"], cfg["servo"], cfg["world"]
        self.period = 0.002
        self.substeps = int(cfg["physics"]["substeps"])
        gear_k = np.asarray(r["gear_stiffness"], dtype=float)
        flexible = tuple(bool(x > 0) for x in gear_k)
        hand_on = w["hand"]["path"] != "none"
        m = copy.copy(_base_model(bool(w["pole"]), hand_on, flexible, float(cfg["physics"]["timestep"])))
        jid = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in JOINT_NAMES]
        if [int(m.jnt_dofadr[j]) for j in jid] != list(range(6)) or [int(m.jnt_qposadr[j]) for j in jid] != list(
            range(6)
        ):  # pragma: no cover - guaranteed by the model's body order
            raise RuntimeError("the link hinges must be the first six degrees of freedom")
        self.flexible = flexible
        motor = []  # the motor-side dof of each joint: the rotor of a two-mass joint, the link of a rigid one
        for i, n in enumerate(JOINT_NAMES):
            if flexible[i]:
                j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"rotor_{n}")
                t = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_TENDON, f"gear{i}")
                m.tendon_stiffness[t] = gear_k[i]
                m.tendon_damping[t] = r["gear_damping"][i]
            else:
                j = jid[i]
            motor.append(j)
        self._motor_dof = np.array([m.jnt_dofadr[j] for j in motor])
        self._motor_qpos = np.array([m.jnt_qposadr[j] for j in motor])
        self._rotor_dof = self._motor_dof[np.asarray(flexible, dtype=bool)]
        self._flex_idx = np.flatnonzero(flexible)
        self._tau = np.zeros(6)
        m.dof_armature[self._motor_dof] = r["armature"]
        m.dof_damping[self._motor_dof] = r["damping"]
        m.dof_frictionloss[self._motor_dof] = r["frictionloss"]
        tau = np.asarray(r["torque_limits"])
        for i in range(6):
            m.jnt_actfrcrange[motor[i]] = (-tau[i], tau[i])
            m.jnt_actfrcrange[jid[i]] = (-tau[i], tau[i])
        self.torque_limits = tau
        ee = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ee")
        m.body_mass[ee] += r["payload"]
        self.model = m
        self.data = mujoco.MjData(m)
        self._scratch = mujoco.MjData(m)
        self.q0 = np.asarray(r["q0"], dtype=float)
        self.torque_constants = np.asarray(r["torque_constants"], dtype=float)
        self.current_noise = float(cfg["sensor"]["current_noise"])
        self.servo_params = ServoParams(
            dead_time=s["dead_time"], accel_limit=s["accel_limit"], pd_frequency_hz=pd_frequency(s),
            damping_ratio=s["damping_ratio"], period=self.period,
        )  # fmt: skip
        self.servo = SpeedJServo(self.servo_params, 6, self.substeps)
        self.pole_info = place_pole(m, self.q0, cfg) if w["pole"] else {}
        self._hand_body = -1
        if hand_on:
            self._hand_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "hand")
            m.body_mass[self._hand_body] = w["hand"]["mass"]
            hj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "hand_x")
            self._hand_dof = slice(int(m.jnt_dofadr[hj]), int(m.jnt_dofadr[hj]) + 3)
            self._hand_qpos = slice(int(m.jnt_qposadr[hj]), int(m.jnt_qposadr[hj]) + 3)
            self._hand_jnt = slice(hj, hj + 3)
            self._palm = (float(w["hand"]["palm_stiffness"]), float(w["hand"]["palm_damping"]))
        mujoco.mj_setConst(m, self.data)
        # gains from the joint inertia at the initial pose (link plus rotor)
        d = self._scratch
        self._set_q(d, self.q0)
        hand_mass = float(m.body_mass[self._hand_body]) if hand_on else 0.0
        if hand_on:  # the servo's gains do not know whether a person holds the arm
            m.body_mass[self._hand_body] = 1e-9
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)
        if hand_on:
            m.body_mass[self._hand_body] = hand_mass
        diag = np.diag(M)
        self.joint_inertia = diag[:6] + np.where(flexible, diag[self._motor_dof], 0.0)
        dt = float(m.opt.timestep)
        self.gear_mode_hz = {  # the rotor-link mode of each two-mass joint (decoupled estimate)
            int(i): math.sqrt(gear_k[i] * (1.0 / diag[self._motor_dof[i]] + 1.0 / diag[i])) / (2 * math.pi)
            for i in self._flex_idx
        }
        for i, f_hz in self.gear_mode_hz.items():  # it must be one the physics step resolves
            wn = 2 * math.pi * f_hz
            if wn * dt > MAX_MODE_W_DT:
                raise ConfigError(
                    f"robot.gear_stiffness[{i}] = {gear_k[i]:g} Nm/rad: the rotor-link mode of joint {i} at "
                    f"{f_hz:.0f} Hz is faster than the {dt * 1e3:g} ms physics step resolves "
                    f"(w dt = {wn * dt:.2f} > {MAX_MODE_W_DT}); use 0 (a rigid joint) or a smaller physics.timestep"
                )
        self.kp, self.kv = pd_gains(self.joint_inertia, pd_frequency(s), s["damping_ratio"])
        m.actuator_gainprm[:6, 0] = self.kp
        m.actuator_biasprm[:6, 0] = 0.0
        m.actuator_biasprm[:6, 1] = -self.kp
        m.actuator_biasprm[:6, 2] = -self.kv
        m.actuator_gainprm[6:, 0] = self.kv
        p0, col = ee_point(m, d, self._full_q(self.q0))
        self._ee_body = ee
        self.hand = Hand(w["hand"], p0, col) if hand_on else None
        self._seed = cfg["seed"] if seed is None else seed
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self, q0: np.ndarray | None = None, seed: int | None = None) -> None:
        """Arm at rest at ``q0`` (default: the scenario's), servo targets there, time 0 (the hand's script too)."""
        m, d = self.model, self.data
        #: s, the twin time at which the hand's script starts (its t = 0): the emulator sets it to the start of the
        #: client's program, so that ``world.hand.t_attach`` and the rest count from the run, not from the emulator's
        #: start; before it the hand is off
        self.hand_t0 = 0.0
        q = self.q0 if q0 is None else np.asarray(q0, dtype=float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q0 must be 6 finite joint angles (rad), got {q0!r}")
        mujoco.mj_resetData(m, d)
        self._set_q(d, q)
        self.servo.reset(q)
        d.ctrl[:] = 0.0
        d.act[:] = q
        mujoco.mj_forward(m, d)
        self._rng = np.random.default_rng(self._seed if seed is None else seed)
        self._noise = np.zeros((1, 6))
        self._noise_i = 0
        self._ee_prev = d.site_xpos[0].tolist()
        self._R_prev = d.xmat[self._ee_body].tolist()
        if self.hand is not None:
            self.hand.reset(self._ee_prev)
            self._hand_prev = self._ee_prev
            self._attach(False)
        self._latch_torque()
        self._read(_ZERO3)

    def _full_q(self, q: np.ndarray) -> np.ndarray:
        """qpos with the links (and the rotors) at q, everything else at qpos0."""
        full = self.model.qpos0.copy()
        full[:6] = q
        full[self._motor_qpos] = q
        return full

    def _set_q(self, d: mujoco.MjData, q: np.ndarray) -> None:
        d.qpos[:] = self._full_q(q)

    def _attach(self, on: bool) -> None:
        """The palm holds the flange (its spring-damper on) or the hand is off (it follows, with no force)."""
        m, d = self.model, self.data
        k, c = self._palm if on else (0.0, 0.0)
        m.jnt_stiffness[self._hand_jnt] = k
        m.dof_damping[self._hand_dof] = c
        if not on:
            d.qpos[self._hand_qpos] = 0.0
            d.qvel[self._hand_dof] = 0.0
        self._hand_on = on

    def _read(self, hand_force: np.ndarray) -> None:
        """Latch this tick's noise sample and hand force; the readings are computed when accessed."""
        if self.current_noise > 0:
            self._noise_i += 1
            if self._noise_i >= len(self._noise):
                self._noise = self._rng.normal(0.0, self.current_noise, size=(1024, 6))
                self._noise_i = 0
        self._hand_force = hand_force

    def _noise_rows(self, n_ticks: int) -> np.ndarray:
        """The current-noise samples (A, shape (n_ticks + 1, 6)) of the reading at reset and after each of the
        next ``n_ticks`` ticks, drawn from the twin's stream in the same blocks as :meth:`tick` draws them (call
        right after :meth:`reset`; it advances the stream, so do not tick this twin afterwards without a reset)."""
        if self.current_noise <= 0:
            return np.zeros((n_ticks + 1, 6))
        blocks = [self._noise]
        while sum(len(b) for b in blocks) < n_ticks + 1:
            blocks.append(self._rng.normal(0.0, self.current_noise, size=(1024, 6)))
        return np.concatenate(blocks)[: n_ticks + 1]

    @property
    def hand_force(self) -> np.ndarray:
        """The hand's force on the end effector during the last tick, world frame, N."""
        return np.array(self._hand_force)

    @property
    def time(self) -> float:
        """Simulated time at the end of the last tick, s."""
        return float(self.data.time)

    @property
    def q(self) -> np.ndarray:
        """actual_q (the links), rad."""
        return self.data.qpos[:6].copy()

    @property
    def qd(self) -> np.ndarray:
        """actual_qd (the links), rad/s."""
        return self.data.qvel[:6].copy()

    @property
    def motor_q(self) -> np.ndarray:
        """Motor-side joint angle (the rotor of a two-mass joint, else the link), rad."""
        return self.data.qpos[self._motor_qpos].copy()

    @property
    def motor_torque(self) -> np.ndarray:
        """Motor torque (PD + gravity feed-forward, after the caps), Nm."""
        return self._tau.copy()

    def _latch_torque(self) -> None:
        """The motor torque of the last physics step: the link's actuator force (its gravity feed-forward, and
        the servo of a rigid joint) plus the rotor's servo of a two-mass joint."""
        f = self.data.qfrc_actuator
        tau = self._tau
        tau[:] = f[:6]
        if self._flex_idx.size:
            tau[self._flex_idx] += f[self._rotor_dof]

    @property
    def gravity(self) -> np.ndarray:
        """f_g at actual_q (MuJoCo's gravity compensation of the last physics step), Nm."""
        return self.data.qfrc_gravcomp[:6].copy()

    @property
    def current(self) -> np.ndarray:
        """actual_current: motor torque / torque constant plus white noise of std ``sensor.current_noise``, A."""
        c = self._tau / self.torque_constants
        if self.current_noise > 0:
            c = c + self._noise[self._noise_i]
        return c

    @property
    def target_qd(self) -> np.ndarray:
        """target_qd: the servo's target velocity v_r, rad/s."""
        return self.servo.v_r.copy()

    @property
    def target_q(self) -> np.ndarray:
        """The servo's target position q_r (the integrator actuators' state), rad."""
        return self.data.act[:6].copy()

    @property
    def in_contact(self) -> bool:
        """The end effector touches the pole."""
        return self.data.ncon > 0

    @property
    def ee_pos(self) -> np.ndarray:
        """End-effector sphere centre (flange + 3 cm), world frame, m."""
        return self.data.site_xpos[0].copy()

    @property
    def saturated(self) -> np.ndarray:
        """Per joint: the servo's torque sits at its cap."""
        return np.abs(self.data.qfrc_actuator[self._motor_dof]) >= self.torque_limits * (1.0 - 1e-9)

    # ------------------------------------------------------------------ one control period
    def tick(self, v_cmd: np.ndarray, accel: float | None = None) -> None:
        """speedJ(v_cmd, accel) for one 2 ms period (accel defaults to ``servo.accel_limit``)."""
        m, d, servo = self.model, self.data, self.servo
        a = self.servo_params.accel_limit if accel is None else float(accel)
        if not ACCEL_RANGE[0] <= a <= ACCEL_RANGE[1]:
            raise ValueError(f"speedJ acceleration must lie in {list(ACCEL_RANGE)} rad/s^2, got {a}")
        v = np.array(v_cmd, dtype=float)
        if v.shape != (6,) or not math.isfinite(v.sum()):
            raise ValueError(f"v_cmd must be 6 finite joint velocities (rad/s), got {v_cmd!r}")
        hf = _ZERO3 if self.hand is None else self._hand_push()
        rem = servo.delay_substeps
        if rem:
            mujoco.mj_step(m, d, rem)
        servo.update(servo.push(v), a)
        d.ctrl[:6] = servo.v_r
        d.ctrl[6:] = servo.v_r
        mujoco.mj_step(m, d, self.substeps - rem)
        if self.hand is not None and not self._hand_on:
            self._hand_follow()
        self._latch_torque()
        if self.current_noise > 0:
            self._read(hf)
        else:
            self._hand_force = hf

    # ------------------------------------------------------------------ the hand's part of a tick
    def _hand_push(self) -> tuple[float, float, float]:
        """Before a tick's physics: the hand's force (and grip torque) from the state at the tick's start, the
        palm attached or released as the hand's script says; returns the palm's force on the flange (N)."""
        d = self.data
        hf = _ZERO3
        hand, T = self.hand, self.period
        hb = self._hand_body
        p = d.xpos[hb].tolist()
        e = self._hand_prev
        fa = hand.force(d.time - self.hand_t0, p, ((p[0] - e[0]) / T, (p[1] - e[1]) / T, (p[2] - e[2]) / T))
        if hand.attached != self._hand_on:
            self._attach(hand.attached)
            p = d.xpos[hb].tolist() if hand.attached else p
        d.xfrc_applied[hb, :3] = fa
        if self._hand_on:
            hf = self._palm_force()
        if hand.grips:
            xfrc = d.xfrc_applied[self._ee_body]
            R = d.xmat[self._ee_body].tolist()
            w = rotation_vector9(self._R_prev, R)
            xfrc[3:] = hand.torque(R, (w[0] / T, w[1] / T, w[2] / T))
            self._R_prev = R
        self._hand_prev = p
        return hf

    def _hand_follow(self) -> None:
        """After a tick's physics with the hand detached: the hand follows the flange."""
        m, d = self.model, self.data
        d.qpos[self._hand_qpos] = 0.0
        d.qvel[self._hand_dof] = 0.0
        mujoco.mj_kinematics(m, d)

    # ------------------------------------------------------------------ helpers
    def _palm_force(self) -> tuple[float, float, float]:
        """The palm's force on the flange (N, world frame): k x + c xd of the hand's slides, rotated to world."""
        d = self.data
        k, c = self._palm
        x, xd = d.qpos[self._hand_qpos], d.qvel[self._hand_dof]
        f = d.xmat[self._ee_body].reshape(3, 3) @ (k * x + c * xd)
        return (float(f[0]), float(f[1]), float(f[2]))

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """f_g(q): the joint torques (Nm) that hold the arm still against gravity at q."""
        m, d = self.model, self._scratch
        d.qpos[:] = self._full_q(q)
        d.qvel[:] = 0
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, d.qfrc_bias)
        return d.qfrc_bias[:6].copy()
