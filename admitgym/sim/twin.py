"""The twin: the UR3e as ur_rtde sees it, one 2 ms control tick at a time.

``tick(v, accel)`` is speedJ(v, accel) followed by one waitPeriod: the command goes through the dead time and
the A* ramp (:mod:`admitgym.sim.servo`), the PD with gravity feed-forward runs inside MuJoCo's substeps
(a ``general`` actuator per joint, tau = kp (q_r - q) + kv (v_r - qd), plus MuJoCo's gravity compensation routed
through the actuator, the sum clamped at the torque caps by the joint's ``actuatorfrcrange``), and the readings
(actual_q, actual_qd, actual_current, target_qd, ...) are those at the end of the tick.

PD gains: kp = I w^2, kv = 2 zeta I w with w = 2 pi ``servo.bandwidth_hz`` and I the diagonal of the joint-space
inertia (links plus rotor armature) at the initial pose.
"""

from __future__ import annotations

import copy
import functools
import math
from collections.abc import Mapping
from typing import Any

import mujoco
import numpy as np

from admitgym.sim.model import load_model
from admitgym.sim.scenario import Scenario, make_scenario
from admitgym.sim.servo import ACCEL_RANGE, ServoParams, SpeedJServo, pd_gains
from admitgym.sim.world import Hand, ee_point, place_pole, rotation_vector9

_ZERO3 = (0.0, 0.0, 0.0)


@functools.lru_cache(maxsize=8)
def _base_model(pole: bool, timestep: float) -> mujoco.MjModel:
    return load_model(pole=pole, timestep=timestep)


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
        m = copy.copy(_base_model(bool(w["pole"]), float(cfg["physics"]["timestep"])))
        m.dof_armature[:] = r["armature"]
        m.dof_damping[:] = r["damping"]
        m.dof_frictionloss[:] = r["frictionloss"]
        tau = np.asarray(r["torque_limits"])
        m.jnt_actfrcrange[:, 0], m.jnt_actfrcrange[:, 1] = -tau, tau
        self.torque_limits = tau
        ee = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ee")
        m.body_mass[ee] += r["payload"]
        self.model = m
        self.data = mujoco.MjData(m)
        mujoco.mj_setConst(m, self.data)
        self._scratch = mujoco.MjData(m)
        self.q0 = np.asarray(r["q0"], dtype=float)
        self.torque_constants = np.asarray(r["torque_constants"], dtype=float)
        self.current_noise = float(cfg["sensor"]["current_noise"])
        self.servo_params = ServoParams(
            dead_time=s["dead_time"], accel_limit=s["accel_limit"], bandwidth_hz=s["bandwidth_hz"],
            damping_ratio=s["damping_ratio"], period=self.period,
        )  # fmt: skip
        self.servo = SpeedJServo(self.servo_params, 6, self.substeps)
        self.pole_info = place_pole(m, self.q0, cfg) if w["pole"] else {}
        # gains from the joint inertia at the initial pose
        d = self._scratch
        d.qpos[:] = self.q0
        mujoco.mj_forward(m, d)
        M = np.zeros((6, 6))
        mujoco.mj_fullM(m, d, M)
        self.joint_inertia = np.diag(M).copy()
        self.kp, self.kv = pd_gains(self.joint_inertia, s["bandwidth_hz"], s["damping_ratio"])
        m.actuator_gainprm[:, 0] = self.kp
        m.actuator_biasprm[:, 0] = 0.0
        m.actuator_biasprm[:, 1] = -self.kp
        m.actuator_biasprm[:, 2] = -self.kv
        self._kvkp = self.kv / self.kp
        p0, col = ee_point(m, d, self.q0)
        self._ee_body = ee
        self.hand = Hand(w["hand"], p0, col) if w["hand"]["path"] != "none" else None
        self._seed = cfg["seed"] if seed is None else seed
        self.reset()

    # ------------------------------------------------------------------ state
    def reset(self, q0: np.ndarray | None = None, seed: int | None = None) -> None:
        """Arm at rest at ``q0`` (default: the scenario's), servo targets there, time 0."""
        m, d = self.model, self.data
        q = self.q0 if q0 is None else np.asarray(q0, dtype=float)
        if q.shape != (6,) or not np.all(np.isfinite(q)):
            raise ValueError(f"q0 must be 6 finite joint angles (rad), got {q0!r}")
        mujoco.mj_resetData(m, d)
        d.qpos[:] = q
        self.servo.reset(q)
        d.ctrl[:] = q
        mujoco.mj_forward(m, d)
        self._rng = np.random.default_rng(self._seed if seed is None else seed)
        self._noise = np.zeros((1, 6))
        self._noise_i = 0
        self._ee_prev = d.site_xpos[0].tolist()
        self._R_prev = d.xmat[self._ee_body].tolist()
        if self.hand is not None:
            self.hand.reset(self._ee_prev)
        self._read(_ZERO3)

    def _read(self, hand_force: np.ndarray) -> None:
        """Latch this tick's noise sample and hand force; the readings are computed when accessed."""
        if self.current_noise > 0:
            self._noise_i += 1
            if self._noise_i >= len(self._noise):
                self._noise = self._rng.normal(0.0, self.current_noise, size=(1024, 6))
                self._noise_i = 0
        self._hand_force = hand_force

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
        """actual_q, rad."""
        return self.data.qpos.copy()

    @property
    def qd(self) -> np.ndarray:
        """actual_qd, rad/s."""
        return self.data.qvel.copy()

    @property
    def motor_torque(self) -> np.ndarray:
        """Motor torque (PD + gravity feed-forward, after the caps), Nm."""
        return self.data.qfrc_actuator.copy()

    @property
    def gravity(self) -> np.ndarray:
        """f_g at actual_q (MuJoCo's gravity compensation of the last physics step), Nm."""
        return self.data.qfrc_gravcomp.copy()

    @property
    def current(self) -> np.ndarray:
        """actual_current: motor torque / torque constant plus white noise of std ``sensor.current_noise``, A."""
        c = self.data.qfrc_actuator / self.torque_constants
        if self.current_noise > 0:
            c = c + self._noise[self._noise_i]
        return c

    @property
    def target_qd(self) -> np.ndarray:
        """target_qd: the servo's target velocity v_r, rad/s."""
        return self.servo.v_r.copy()

    @property
    def target_q(self) -> np.ndarray:
        """The servo's target position q_r, rad."""
        return self.servo.q_r.copy()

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
        """Per joint: the motor torque sits at its cap."""
        return np.abs(self.data.qfrc_actuator) >= self.torque_limits * (1.0 - 1e-9)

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
        hf = _ZERO3
        if self.hand is not None:
            hand, T = self.hand, self.period
            p = d.site_xpos[0].tolist()
            e = self._ee_prev
            hf = hand.force(d.time, p, ((p[0] - e[0]) / T, (p[1] - e[1]) / T, (p[2] - e[2]) / T))
            xfrc = d.xfrc_applied[self._ee_body]
            xfrc[:3] = hf
            if hand.grips:
                R = d.xmat[self._ee_body].tolist()
                w = rotation_vector9(self._R_prev, R)
                xfrc[3:] = hand.torque(R, (w[0] / T, w[1] / T, w[2] / T))
                self._R_prev = R
            self._ee_prev = p
        rem = servo.delay_substeps
        if rem:
            mujoco.mj_step(m, d, rem)
        servo.update(servo.push(v), a)
        np.multiply(self._kvkp, servo.v_r, out=d.ctrl)
        d.ctrl += servo.q_r
        mujoco.mj_step(m, d, self.substeps - rem)
        if self.current_noise > 0:
            self._read(hf)
        else:
            self._hand_force = hf

    # ------------------------------------------------------------------ helpers
    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """f_g(q): the joint torques (Nm) that hold the arm still against gravity at q."""
        m, d = self.model, self._scratch
        d.qpos[:] = q
        d.qvel[:] = 0
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_rne(m, d, 0, d.qfrc_bias)
        return d.qfrc_bias.copy()
