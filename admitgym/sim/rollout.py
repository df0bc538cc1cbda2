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

from admitgym.control.admittance import AdmittanceController
from admitgym.control.params import LimiterParams
from admitgym.sim.force import dead_zone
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


def desired_position(cfg: dict[str, Any], t: np.ndarray) -> np.ndarray:
    """p_d(t) of the controlled joints, (n, len(joints))."""
    c = cfg["controller"]
    joints = c["joints"]
    start = np.asarray(cfg["robot"]["q0"])[joints] if c["pd_start"] is None else np.full(len(joints), c["pd_start"])
    ramp = c["pd_rate"] * np.maximum(0.0, t - c["pd_t0"])
    return start[None, :] + ramp[:, None]


def run_scenario(
    scenario: Scenario | Mapping[str, Any] | str,
    params: LimiterParams | None = None,
    variant: str = "cP",
    seed: int | None = None,
    twin: Twin | None = None,
) -> Rollout:
    """Run ``scenario`` with the controller ``variant`` (cP, cN, linear) and ``params`` (default: Table 1).

    ``controller.K`` in the scenario, when set, replaces the profile's K. ``seed`` (default: the scenario's)
    seeds the current noise. Pass a ``twin`` built from the same scenario to skip its construction.
    """
    if isinstance(scenario, str):
        scenario = load_scenario(scenario)
    elif not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    cfg = scenario.config
    params = LimiterParams.paper() if params is None else params
    if cfg["controller"]["K"] is not None:
        params = params.replace(K=cfg["controller"]["K"])
    joints = list(cfg["controller"]["joints"])
    nc = len(joints)
    if params.n_joints not in (None, nc):
        if params.n_joints == 6:
            params = LimiterParams(**{s: tuple(np.asarray(getattr(params, s))[joints]) for s in
                                      ("M", "B", "K", "V", "A", "J", "P", "H", "Js", "Jy")}, T=params.T)  # fmt: skip
        else:
            raise ValueError(f"params have {params.n_joints} joints, the scenario controls {nc}")
    seed = cfg["seed"] if seed is None else int(seed)
    if twin is None:
        twin = Twin(scenario, seed=seed)
    twin.reset(seed=seed)
    T = twin.period
    n = int(round(cfg["duration"] / T))
    t = (np.arange(n) + 1) * T
    pd = desired_position(cfg, np.arange(n) * T)
    ctrl = AdmittanceController(params, variant, nc)
    ideal = AdmittanceController(params, "linear", nc)
    q0 = twin.q[joints]
    ctrl.reset(q0, pd[0])
    ideal.reset(q0, pd[0])
    kt = twin.torque_constants
    F = np.asarray(cfg["sensor"]["dead_zone"])
    accel = cfg["servo"]["accel_limit"]
    out = {k: np.empty((n, nc)) for k in ("q", "v", "a", "j", "f", "v_ideal", "q_ideal")}
    q_meas, qd_meas, tqd, f_c, tau = (np.empty((n, 6)) for _ in range(5))
    sat = np.empty((n, 6), dtype=bool)
    contact = np.empty(n, dtype=bool)
    ee, hf, anchor = (np.empty((n, 3)) for _ in range(3))
    vfull = np.zeros(6)
    hand = twin.hand
    for k in range(n):
        fc = kt * twin.current
        f = dead_zone(-fc + twin.gravity, F)[joints]
        pdk = pd[k]
        ctrl.step(f, pdk)
        out["q_ideal"][k] = ideal.step(f, pdk)
        out["v_ideal"][k] = ideal.velocity
        v = ctrl.velocity
        vfull[joints] = v
        twin.tick(vfull, accel)
        out["q"][k] = ctrl.position
        out["v"][k] = v
        out["a"][k] = ctrl.acceleration
        out["j"][k] = ctrl.jerk
        out["f"][k] = f
        q_meas[k] = twin.q
        qd_meas[k] = twin.qd
        tqd[k] = twin.target_qd
        f_c[k] = fc
        tau[k] = twin.motor_torque
        sat[k] = twin.saturated
        contact[k] = twin.in_contact
        ee[k] = twin.ee_pos
        hf[k] = twin.hand_force
        anchor[k] = hand.anchor if (hand is not None and hand.attached) else np.nan
    # f_c row k is the estimate the controller used at tick k (readings of tick k-1): shift to align with t
    f_c = np.vstack([f_c[1:], kt * twin.current])
    w0, w1 = cfg["metrics"]["window"]
    if w0 is None:
        hit = np.flatnonzero(contact)
        w0 = float(t[hit[0]]) if hit.size else 0.0
    w1 = float(t[-1]) if w1 is None else float(w1)
    h = cfg["world"]["hand"]
    if h["path"] == "push_hold_release":
        free = (t >= h["t_attach"]) & (t < h["t_push_end"])
    elif h["path"] == "circle":
        free = t >= h["t_attach"]
    else:
        hit = np.flatnonzero(contact)
        free = t < (t[hit[0]] if hit.size else np.inf)
    return Rollout(
        scenario=scenario.name, variant=variant, joints=joints, t=t, pd=pd, q_meas=q_meas, qd_meas=qd_meas,
        target_qd=tqd, f_c=f_c, motor_torque=tau, contact=contact, ee=ee, hand_force=hf, anchor=anchor,
        saturated=sat, window=(float(w0), w1), free=free, settings=scenario.settings(), **out,
    )  # fmt: skip
