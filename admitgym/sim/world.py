"""The world around the arm: the aluminium pole fixed to the base, and the hand.

Pole. A vertical capsule (``pole_radius``) placed so that the end-effector sphere touches it when joint 0 is at
``contact_angle`` (the other joints at q0), on the side the arm moves towards. Its contact stiffness
(N/m) and damping (N s/m) are set through MuJoCo's direct solref form. MuJoCo's soft contact scales the
direct-form numbers by the regularisation of the solver, so the physical static stiffness is
ratio * (-solref[0]) (slightly penetration-dependent); :func:`place_pole` measures that ratio at the contact
pose, at the penetration of a 20 N push (the stiffness set is the secant stiffness there), with a two-point static
solve (two ``mj_forward`` calls: the contact force is affine in the load, equilibrium is force = load) and
sets solref = (-k / ratio, -c / ratio). The damping is assumed to scale by the same ratio.

Hand. A spring-damper between a scripted anchor and the end-effector sphere, applied as a Cartesian force
(``xfrc_applied``) once per 2 ms tick (zero-order hold over the physics substeps; a hand's bandwidth is far
below 250 Hz). Paths: ``push_hold_release`` (Experiment I: the anchor moves along the +q0 tangent at
``push_speed`` from ``t_attach`` to ``t_push_end`` (period A); then the hand grasps the end effector where it
is, the anchor offset so that the hand force is continuous, with the grasp stiffness and damping until
``t_hold_end`` (period B); then it lets go) and ``circle`` (Experiment III: the anchor runs a horizontal circle
of ``circle_radius`` through the initial end-effector position, one lap per ``circle_period``, from
``t_attach`` on). While attached, the grip also holds the end effector's orientation with a rotational
spring-damper (``rot_stiffness`` Nm/rad, ``rot_damping`` Nm s/rad), as a hand that grips the flange does: a
point force alone folds the light wrist joints of a joint-space admittance.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from admitgym.sim.model import EE_RADIUS

#: solimp of the pole contact (dmin = dmax: constant impedance, so the stiffness is linear).
POLE_SOLIMP = (0.99, 0.99, 0.001, 0.5, 2.0)


def ee_point(m: mujoco.MjModel, d: mujoco.MjData, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """End-effector sphere centre and the Jacobian column of joint 0 (m/rad) at q (uses d as scratch)."""
    d.qpos[:] = q
    d.qvel[:] = 0
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    jp = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jp, None, 0)
    return d.site_xpos[0].copy(), jp[:, 0].copy()


def place_pole(m: mujoco.MjModel, q0: np.ndarray, cfg: dict[str, Any]) -> dict[str, float]:
    """Move the pole geom of ``m`` and set its solref from ``cfg['world']``; returns what was set."""
    w = cfg["world"]
    gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "pole")
    d = mujoco.MjData(m)
    qc = np.array(q0, dtype=float)
    side = -1.0 if w["contact_angle"] <= q0[0] else 1.0
    qc[0] = w["contact_angle"]
    p, col = ee_point(m, d, qc)
    tangent = col / np.linalg.norm(col)
    radius = w["pole_radius"]
    centre = p + side * tangent * (EE_RADIUS + radius)
    half = 0.3
    m.geom_pos[gid] = (centre[0], centre[1], half)
    m.geom_size[gid, :2] = (radius, half)
    m.geom_solimp[gid] = POLE_SOLIMP
    m.geom_solref[gid] = (-1.0e4, -1.0)
    # two-point static solve at the penetration of a 20 N push (the contact scenario's ~6 Nm at ~0.3 m):
    # MuJoCo's soft contact is not quite linear in the penetration, so calibrate where the scenario works
    r0 = float(np.clip(20.0 / max(w["pole_stiffness"], 1.0), 1e-5, 2e-3))
    qp = qc.copy()
    qp[0] += side * r0 / np.linalg.norm(col)
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ee")
    forces = []
    for load in (0.0, 10.0):
        d.qpos[:] = qp
        d.qvel[:] = 0
        d.ctrl[:] = 0
        saved = m.actuator_gainprm[:, 0].copy(), m.actuator_biasprm[:, :3].copy()
        m.actuator_gainprm[:, 0] = 0
        m.actuator_biasprm[:, :3] = 0
        d.xfrc_applied[:] = 0
        d.xfrc_applied[bid, :3] = side * tangent * load
        mujoco.mj_forward(m, d)
        m.actuator_gainprm[:, 0], m.actuator_biasprm[:, :3] = saved
        f6 = np.zeros(6)
        fn = 0.0
        for i in range(d.ncon):
            mujoco.mj_contactForce(m, d, i, f6)
            fn += f6[0]
        forces.append(fn)
    slope = (forces[1] - forces[0]) / 10.0
    if d.ncon == 0 or not 0 <= slope < 1 or forces[0] <= 0:
        raise RuntimeError("pole calibration failed: the end effector does not touch the pole at contact_angle")
    load = forces[0] / (1.0 - slope)
    ratio = load / r0 / 1.0e4
    if not math.isfinite(ratio) or ratio <= 0:
        raise RuntimeError("pole calibration failed")
    m.geom_solref[gid] = (-w["pole_stiffness"] / ratio, -w["pole_damping"] / ratio)
    return {"pole_x": float(centre[0]), "pole_y": float(centre[1]), "solref_ratio": float(ratio)}


def rotation_vector(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Small-angle rotation vector (world frame, rad) that turns orientation Ra into Rb:
    0.5 * sum_i Ra[:, i] x Rb[:, i] (exact direction, sin of the angle as magnitude)."""
    S = Rb @ Ra.T
    return 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


class Hand:
    """The scripted hand of ``cfg['world']['hand']``: call :meth:`force` once per tick."""

    def __init__(self, h: dict[str, Any], p0: np.ndarray, tangent: np.ndarray) -> None:
        self.h = h
        self.path = h["path"]
        self.p0 = np.array(p0, dtype=float)
        self.tangent = tangent / np.linalg.norm(tangent)
        self._grasp: np.ndarray | None = None
        self.anchor = self.p0.copy()
        self.attached = False
        self._last = np.zeros(3)
        self._R0: np.ndarray | None = None

    def reset(self, p0: np.ndarray) -> None:
        self.p0 = np.array(p0, dtype=float)
        self._grasp = None
        self.anchor = self.p0.copy()
        self.attached = False
        self._last = np.zeros(3)
        self._R0: np.ndarray | None = None

    def torque(self, R: np.ndarray, w: np.ndarray) -> np.ndarray:
        """The grasp's torque (Nm, world frame) holding the end effector's orientation R (3x3, world) at the
        orientation it had when the hand took it; w is the angular velocity (rad/s). Zero when not attached."""
        if not self.attached:
            self._R0 = None
            return np.zeros(3)
        if self._R0 is None:
            self._R0 = R.copy()
        e = rotation_vector(R, self._R0)
        return self.h["rot_stiffness"] * e - self.h["rot_damping"] * w

    def force(self, t: float, p: np.ndarray, v: np.ndarray) -> np.ndarray:
        """The hand's force on the end effector (N, world frame) at time t, sphere centre p, velocity v."""
        h = self.h
        if self.path == "none" or t < h["t_attach"]:
            self.attached = False
            return np.zeros(3)
        s = t - h["t_attach"]
        if self.path == "push_hold_release":
            if t < h["t_push_end"]:
                u = h["push_speed"]
                self.anchor = self.p0 + self.tangent * (u * s)
                va = self.tangent * u
                k, c = h["stiffness"], h["damping"]
            elif t < h["t_hold_end"]:
                if self._grasp is None:  # grasp where the end effector is, with the push force continuous
                    self._grasp = p + self._last / h["grasp_stiffness"] if h["grasp_stiffness"] > 0 else p.copy()
                self.anchor = self._grasp
                va = np.zeros(3)
                k, c = h["grasp_stiffness"], h["grasp_damping"]
            else:
                self.attached = False
                return np.zeros(3)
        else:  # circle in the horizontal plane through p0, centre at p0 - R x
            R, w = h["circle_radius"], 2.0 * math.pi / h["circle_period"]
            th = w * s
            self.anchor = self.p0 + R * np.array([math.cos(th) - 1.0, math.sin(th), 0.0])
            va = R * w * np.array([-math.sin(th), math.cos(th), 0.0])
            k, c = h["stiffness"], h["damping"]
        self.attached = True
        self._last = k * (self.anchor - p) + c * (va - v)
        return self._last
