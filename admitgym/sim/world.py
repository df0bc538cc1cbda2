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


def rotation_vector9(Ra: list[float], Rb: list[float]) -> tuple[float, float, float]:
    """:func:`rotation_vector` on row-major 3x3 rotations given as 9 floats (S = Rb Ra^T)."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = Ra
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = Rb
    s21 = b6 * a3 + b7 * a4 + b8 * a5
    s12 = b3 * a6 + b4 * a7 + b5 * a8
    s02 = b0 * a6 + b1 * a7 + b2 * a8
    s20 = b6 * a0 + b7 * a1 + b8 * a2
    s10 = b3 * a0 + b4 * a1 + b5 * a2
    s01 = b0 * a3 + b1 * a4 + b2 * a5
    return (0.5 * (s21 - s12), 0.5 * (s02 - s20), 0.5 * (s10 - s01))


def rotation_vector(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Small-angle rotation vector (world frame, rad) that turns orientation Ra into Rb:
    0.5 * sum_i Ra[:, i] x Rb[:, i] (exact direction, sin of the angle as magnitude)."""
    S = Rb @ Ra.T
    return 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


class Hand:
    """The scripted hand of ``cfg['world']['hand']``: call :meth:`force` (and :meth:`torque`) once per tick.

    Computed in Python floats (3-vectors are too small for numpy to pay off at 500 Hz)."""

    def __init__(self, h: dict[str, Any], p0: np.ndarray, tangent: np.ndarray) -> None:
        self.h = h
        self.path = h["path"]
        tangent = np.asarray(tangent, dtype=float)
        self.tangent = tuple((tangent / np.linalg.norm(tangent)).tolist())
        self.grips = h["rot_stiffness"] > 0 or h["rot_damping"] > 0
        self.reset(p0)

    def reset(self, p0: np.ndarray) -> None:
        self.p0 = tuple(float(x) for x in p0)
        self._grasp: tuple[float, float, float] | None = None
        self.anchor = self.p0
        self.attached = False
        self._last = (0.0, 0.0, 0.0)
        self._R0: list[float] | None = None

    def torque(self, R: list[float], w: tuple[float, float, float]) -> tuple[float, float, float]:
        """The grip's torque (Nm, world frame) holding the end effector's orientation R (9 floats, row-major
        world rotation) at the orientation it had when the hand took it; w is the angular velocity (rad/s)."""
        if not self.attached:
            self._R0 = None
            return (0.0, 0.0, 0.0)
        if self._R0 is None:
            self._R0 = list(R)
        ex, ey, ez = rotation_vector9(R, self._R0)
        k, c = self.h["rot_stiffness"], self.h["rot_damping"]
        return (k * ex - c * w[0], k * ey - c * w[1], k * ez - c * w[2])

    def force(
        self, t: float, p: tuple[float, float, float], v: tuple[float, float, float]
    ) -> tuple[float, float, float]:
        """The hand's force on the end effector (N, world frame) at time t, sphere centre p, velocity v."""
        h = self.h
        zero = (0.0, 0.0, 0.0)
        if self.path == "none" or t < h["t_attach"]:
            self.attached = False
            return zero
        s = t - h["t_attach"]
        tx, ty, tz = self.tangent
        if self.path == "push_hold_release":
            if t < h["t_push_end"]:
                u = h["push_speed"]
                x0, y0, z0 = self.p0
                us = u * s
                self.anchor = (x0 + tx * us, y0 + ty * us, z0 + tz * us)
                va = (tx * u, ty * u, tz * u)
                k, c = h["stiffness"], h["damping"]
            elif t < h["t_hold_end"]:
                if self._grasp is None:  # grasp where the end effector is, with the push force continuous
                    kg = h["grasp_stiffness"]
                    fx, fy, fz = self._last if kg > 0 else zero
                    kg = kg if kg > 0 else 1.0
                    self._grasp = (p[0] + fx / kg, p[1] + fy / kg, p[2] + fz / kg)
                self.anchor = self._grasp
                va = zero
                k, c = h["grasp_stiffness"], h["grasp_damping"]
            else:
                self.attached = False
                return zero
        else:  # circle in the horizontal plane through p0, centre at p0 - R x
            R, w = h["circle_radius"], 2.0 * math.pi / h["circle_period"]
            th = w * s
            ct, st = math.cos(th), math.sin(th)
            x0, y0, z0 = self.p0
            self.anchor = (x0 + R * (ct - 1.0), y0 + R * st, z0)
            va = (-R * w * st, R * w * ct, 0.0)
            k, c = h["stiffness"], h["damping"]
        self.attached = True
        a = self.anchor
        self._last = (
            k * (a[0] - p[0]) + c * (va[0] - v[0]),
            k * (a[1] - p[1]) + c * (va[1] - v[1]),
            k * (a[2] - p[2]) + c * (va[2] - v[2]),
        )
        return self._last
