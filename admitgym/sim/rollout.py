"""One scenario rollout: the admittance controller of eq. (28) driving the twin through speedJ at 500 Hz.

Per tick k: the force estimate f_k (eq. 38) from the readings of the previous tick, the desired position
p_d,k, the controller step (eq. 28) on the controlled joints, v_k = (q_k - q_{k-1}) / T sent by speedJ with
A* = ``servo.accel_limit`` (the other joints get v = 0), one twin tick. Alongside, the linear admittance eq. (5)
(the ``linear`` variant, no limits) runs open loop on the same f_k and p_d,k: the ideal reference of the
responsiveness metric.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import signal

from admitgym.control.admittance import AdmittanceController
from admitgym.control.params import SYMBOLS, LimiterParams
from admitgym.control.schedule import Schedule
from admitgym.sim.scenario import Scenario, load_scenario
from admitgym.sim.twin import Twin


@dataclass
class Rollout:
    """Time series of one run, one row per 2 ms tick (after the tick). Joint arrays: (n, 6) for all joints,
    (n, len(joints)) for the controlled ones."""

    scenario: str
    variant: str
    joints: list[int]
    t: np.ndarray  # s
    q: np.ndarray  # commanded q_k (controlled joints), rad
    v: np.ndarray  # commanded v_k, rad/s
    a: np.ndarray  # a_k, rad/s^2
    j: np.ndarray  # j_k, rad/s^3
    f: np.ndarray  # force estimate fed to the controller, Nm
    pd: np.ndarray  # desired position, rad
    q_meas: np.ndarray  # actual_q, all joints, rad
    qd_meas: np.ndarray  # actual_qd, all joints, rad/s
    target_qd: np.ndarray  # v_r, all joints, rad/s
    f_c: np.ndarray  # estimated motor torque k_t c, all joints, Nm
    motor_torque: np.ndarray  # true motor torque, all joints, Nm
    contact: np.ndarray  # bool, end effector touches the pole
    ee: np.ndarray  # end-effector path, (n, 3), m
    hand_force: np.ndarray  # (n, 3), N
    anchor: np.ndarray  # hand anchor, (n, 3), m (NaN when the hand is off)
    v_ideal: np.ndarray  # velocity of the linear admittance eq. (5) on the same f, rad/s
    q_ideal: np.ndarray  # its position, rad
    saturated: np.ndarray  # bool (n, 6): motor torque at the cap
    window: tuple[float, float]  # statistics window (s), from the scenario (start: first contact if null)
    free: np.ndarray  # bool: free-motion ticks for the responsiveness metric
    settings: dict[str, Any] = field(default_factory=dict)
    active_set: np.ndarray | None = None  # int (n, len(joints)): a schedule's active set per tick (None: no schedule)


def desired_position(cfg: dict[str, Any], t: np.ndarray) -> np.ndarray:
    """p_d(t) of the controlled joints, (n, len(joints))."""
    c = cfg["controller"]
    joints = c["joints"]
    start = np.asarray(cfg["robot"]["q0"])[joints] if c["pd_start"] is None else np.full(len(joints), c["pd_start"])
    ramp = c["pd_rate"] * np.maximum(0.0, t - c["pd_t0"])
    return start[None, :] + ramp[:, None]


def ideal_admittance(
    params: LimiterParams, f: np.ndarray, pd: np.ndarray, q0: np.ndarray, T: float
) -> tuple[np.ndarray, np.ndarray]:
    """The linear admittance eq. (5) discretised as eq. (17) (the ``linear`` variant) on a whole force series,
    starting at rest at q0: e_k = ((2M + BT) e_{k-1} - M e_{k-2} + T^2 f_k) / (M + BT + KT^2), q_k = p_d,k + e_k.
    Returns (q, v) with v_k = (q_k - q_{k-1}) / T; columns are joints."""
    nc = f.shape[1]
    p = params.arrays(nc)
    q = np.empty_like(f)
    for i in range(nc):
        M, B, K = float(p["M"][i]), float(p["B"][i]), float(p["K"][i])
        D = M + B * T + K * T * T
        b, a = [T * T / D], [1.0, -(2 * M + B * T) / D, M / D]
        e0 = q0[i] - pd[0, i]
        zi = signal.lfiltic(b, a, y=[e0, e0], x=[0.0])
        q[:, i] = pd[:, i] + signal.lfilter(b, a, f[:, i], zi=zi)[0]
    v = np.diff(np.vstack([q0[None, :], q]), axis=0) / T
    return q, v


def controller_params(cfg: dict[str, Any], params: LimiterParams | Schedule | None) -> LimiterParams | Schedule:
    """The limiter parameters a scenario's controller runs with: ``params`` (default: Table 1) with the
    scenario's ``controller.K`` when set, and a six-joint set sliced to the controlled joints. A
    :class:`~admitgym.control.schedule.Schedule` gets the same for each of its sets and its levels."""
    if isinstance(params, Schedule):
        joints = list(cfg["controller"]["joints"])
        sets = tuple(controller_params(cfg, p) for p in params.sets)

        def sliced(v: Any) -> Any:
            return tuple(v[i] for i in joints) if isinstance(v, tuple) and len(v) == 6 != len(joints) else v

        on = tuple(sliced(v) for v in params.threshold_on)
        off = tuple(sliced(v) for v in params.threshold_off)
        return Schedule(sets, on, off, params.dwell)
    params = LimiterParams.paper() if params is None else params
    if cfg["controller"]["K"] is not None:
        params = params.replace(K=cfg["controller"]["K"])
    joints = list(cfg["controller"]["joints"])
    nc = len(joints)
    if params.n_joints not in (None, nc):
        if params.n_joints != 6:
            raise ValueError(f"params have {params.n_joints} joints, the scenario controls {nc}")
        sliced = {}
        for s in SYMBOLS:
            val = getattr(params, s)
            sliced[s] = tuple(val[i] for i in joints) if isinstance(val, tuple) else val
        params = params.replace(**sliced)
    return params


def as_scenario(scenario: Scenario | Mapping[str, Any] | str) -> Scenario:
    """A :class:`Scenario` from a scenario, a name or a mapping of overrides."""
    if isinstance(scenario, Scenario):
        return scenario
    return load_scenario(scenario)


#: The series a rollout loop records, one row per tick (see :func:`finish_rollout`).
RECORDED = ("q", "f", "current", "q_meas", "qd_meas", "target_qd", "motor_torque", "servo_torque", "ncon", "ee",
            "hand_force", "anchor")  # fmt: skip


def finish_rollout(
    scenario: Scenario,
    variant: str,
    params: LimiterParams | Schedule,
    q0: np.ndarray,
    pd: np.ndarray,
    rec: Mapping[str, np.ndarray],
    torque_constants: np.ndarray,
    torque_limits: np.ndarray,
    T: float = 0.002,
) -> Rollout:
    """The :class:`Rollout` of a finished run from the series its loop recorded (:data:`RECORDED`, one row per
    tick, n ticks): q (commanded q_k), f (force fed to the controller), current (actual_current after the tick),
    q_meas, qd_meas, target_qd, motor_torque, servo_torque (the servo's actuator force on each motor-side dof),
    ncon, ee, hand_force, anchor (NaN when the hand is off). ``q0`` and ``pd`` are the controlled joints' start
    and desired positions. Shared by :func:`run_scenario` and :func:`admitgym.sim.batch.run_batch`, so a
    derived series added here reaches both."""
    cfg = scenario.config
    joints = list(cfg["controller"]["joints"])
    q_cmd, f_log = rec["q"], rec["f"]
    n = len(q_cmd)
    t = (np.arange(n) + 1) * T
    contact = rec["ncon"] > 0
    f_c = rec["current"] * torque_constants  # row k: the estimate read after tick k
    sat = np.abs(rec["servo_torque"]) >= torque_limits * (1.0 - 1e-9)  # the servo's torque at its cap
    # commanded v, a, j from the q_k series (the controller's own definitions, eqs. 11, 13, 15)
    qh = np.vstack([np.repeat(q0[None, :], 3, axis=0), q_cmd])
    v = np.diff(qh, axis=0)[2:] / T
    a = np.diff(qh, 2, axis=0)[1:] / T**2
    j = np.diff(qh, 3, axis=0) / T**3
    # eq. (5) needs M, B, K alone, which every set of a schedule shares
    q_ideal, v_ideal = ideal_admittance(params.sets[0] if isinstance(params, Schedule) else params, f_log, pd, q0, T)
    out = {"q": q_cmd, "v": v, "a": a, "j": j, "f": f_log, "q_ideal": q_ideal, "v_ideal": v_ideal}
    w0, w1 = cfg["metrics"]["window"]
    if w0 is None:
        hit = np.flatnonzero(contact)
        w0 = float(t[hit[0]]) if hit.size else 0.0
    w1 = float(t[-1]) if w1 is None else min(float(w1), float(t[-1]))  # a shorter run has a shorter window
    h = cfg["world"]["hand"]
    if h["path"] == "push_hold_release":
        free = (t >= h["t_attach"]) & (t < h["t_push_end"])
    elif h["path"] == "circle":
        free = t >= h["t_attach"]
    else:
        hit = np.flatnonzero(contact)
        free = t < (t[hit[0]] if hit.size else np.inf)
    return Rollout(
        scenario=scenario.name, variant=variant, joints=joints, t=t, pd=pd, q_meas=rec["q_meas"],
        qd_meas=rec["qd_meas"], target_qd=rec["target_qd"], f_c=f_c, motor_torque=rec["motor_torque"],
        contact=contact, ee=rec["ee"], hand_force=rec["hand_force"], anchor=rec["anchor"], saturated=sat,
        window=(float(w0), w1), free=free, settings=scenario.settings(), active_set=rec.get("active"), **out,
    )  # fmt: skip


def run_scenario(
    scenario: Scenario | Mapping[str, Any] | str,
    params: LimiterParams | Schedule | None = None,
    variant: str = "cP",
    seed: int | None = None,
    twin: Twin | None = None,
) -> Rollout:
    """Run ``scenario`` with the controller ``variant`` (cP, cN, linear) and ``params`` (default: Table 1), one
    parameter set or a :class:`~admitgym.control.schedule.Schedule` (its active sets in ``Rollout.active_set``).

    ``controller.K`` in the scenario, when set, replaces the profile's K. ``seed`` (default: the scenario's)
    seeds the current noise. Pass a ``twin`` built from the same scenario to skip its construction.
    :func:`admitgym.sim.batch.run_batch` runs many of these in lockstep, with the same results.
    """
    scenario = as_scenario(scenario)
    cfg = scenario.config
    params = controller_params(cfg, params)
    joints = list(cfg["controller"]["joints"])
    nc = len(joints)
    seed = cfg["seed"] if seed is None else int(seed)
    if twin is None:
        twin = Twin(scenario, seed=seed)
    twin.reset(seed=seed)
    T = twin.period
    n = round(cfg["duration"] / T)
    pd = desired_position(cfg, np.arange(n) * T)
    ctrl = AdmittanceController(params, variant, nc)
    q0 = twin.q[joints]
    ctrl.reset(q0, pd[0])
    kt = twin.torque_constants
    F = np.asarray(cfg["sensor"]["dead_zone"])[joints]
    nF = -F
    accel = cfg["servo"]["accel_limit"]
    q_cmd, f_log = np.empty((n, nc)), np.empty((n, nc))
    q_meas, qd_meas, tqd, cur, tau = (np.empty((n, 6)) for _ in range(5))
    ncon = np.empty(n, dtype=int)
    servo_tau = np.empty((n, 6))
    motor = twin._motor_dof
    ee, hf, anchor = np.empty((n, 3)), np.empty((n, 3)), np.full((n, 3), np.nan)
    vfull = np.zeros(6)
    hand = twin.hand
    d = twin.data
    servo = twin.servo
    c = twin.current
    qpos, qvel, grav = d.qpos[:6], d.qvel[:6], d.qfrc_gravcomp[:6]
    scheduled = isinstance(params, Schedule)
    active = np.zeros((n, nc), dtype=np.int64) if scheduled else None
    for k in range(n):
        x = (grav - kt * c)[joints]
        f = x - np.minimum(np.maximum(x, nF), F)  # dzn_[-F, F](x), eq. (38b)
        q_cmd[k] = ctrl.step(f, pd[k])
        if scheduled:
            active[k] = ctrl.active_set
        vfull[joints] = ctrl.velocity
        twin.tick(vfull, accel)
        tau[k] = twin._tau
        c = twin.current
        f_log[k] = f
        cur[k] = c
        q_meas[k] = qpos
        qd_meas[k] = qvel
        tqd[k] = servo.v_r
        servo_tau[k] = d.qfrc_actuator[motor]
        ncon[k] = d.ncon
        ee[k] = d.site_xpos[0]
        if hand is not None:
            hf[k] = twin._hand_force
            if hand.attached:
                anchor[k] = hand.anchor
    if hand is None:
        hf[:] = 0.0
    rec = {
        "q": q_cmd, "f": f_log, "current": cur, "q_meas": q_meas, "qd_meas": qd_meas, "target_qd": tqd,
        "motor_torque": tau, "servo_torque": servo_tau, "ncon": ncon, "ee": ee, "hand_force": hf, "anchor": anchor,
    }  # fmt: skip
    if scheduled:
        rec["active"] = active
    return finish_rollout(scenario, variant, params, q0, pd, rec, kt, twin.torque_limits, T)
