"""The world around the arm: the aluminium pole fixed to the base, and the hand.

Pole. The paper's pole is an aluminium rod clamped to the robot's base. What the end effector feels is the
rod's first bending mode at the contact height h: a cantilever of static stiffness 3 E I / h^3 with a modal
mass of 33/140 of the rod's mass above the clamp (Rayleigh) and a structural damping ratio of a few percent
(I = pi r^4 / 4; E = 69 GPa, density 2700 kg/m^3 for aluminium). The twin models that mode explicitly: a body
of mass ``world.pole_mass`` on a slide joint along the contact normal, with MuJoCo joint stiffness
``world.pole_stiffness`` (N/m) and damping ``world.pole_damping`` (N s/m), touched through a stiff contact
(solref time constant 2 ms, impedance 0.99: a near-rigid sphere-on-rod contact, whose Hertz stiffness is
of order 1e7 N/m, two orders above the rod's). The impedance the end effector feels is then
k + i w c - w^2 m (tested from 1 to 20 Hz). :func:`pole_mode` gives the cantilever figures for a rod. A mode
faster than the 0.5 ms physics step resolves (w dt > ``MAX_MODE_W_DT``, about 220 Hz) gets the smallest modal
mass that the step resolves instead; :attr:`Twin.pole_info` reports the mass in use.

Hand. The person's hand and forearm: a point mass ``hand.mass`` held to the flange by the palm (a
spring-damper ``palm_stiffness``, ``palm_damping`` on three slide joints of the model, so MuJoCo integrates
it implicitly) and driven by the arm's own impedance, a spring-damper between the hand and a scripted
anchor (the person's intended hand position, an equilibrium point), applied as a Cartesian force on the
hand mass once per 2 ms tick (zero-order hold; the arm's impedance is below 10 Hz). Published ranges for the
human arm's end-point impedance in posture: mass of the order of 1-3 kg, stiffness hundreds of N/m relaxed to
a few thousand with co-contraction, damping of the order of 10-50 N s/m (Mussa-Ivaldi, Hogan and Bizzi 1985,
J. Neurosci. 5(10); Dolan, Friedman and Mussa-Ivaldi 1993, IEEE Trans. SMC 23(3); Tsuji, Morasso, Goto and
Ito 1995, Biol. Cybern. 72). The palm's tissue stiffness and damping are guesses with wide ranges
(configs/twin/ensemble.yaml). Paths: ``push_hold_release`` (Experiment I: the anchor moves along the +q0
tangent at ``push_speed`` from ``t_attach`` to ``t_push_end`` (period A) with the arm impedance
``stiffness``, ``damping``; then the person grasps and holds the end effector where it is (period B) with the
co-contracted arm impedance ``grasp_stiffness``, ``grasp_damping``, the anchor offset so that the force is
continuous, until ``t_hold_end``; then lets go) and ``circle`` (Experiment III: the anchor runs a horizontal
circle of ``circle_radius`` through the initial end-effector position, one lap per ``circle_period``, from
``t_attach`` on). While attached, the grip also holds the end effector's orientation with a rotational
spring-damper (``rot_stiffness`` Nm/rad, ``rot_damping`` Nm s/rad), as a hand that grips the flange does: a
point force alone folds the light wrist joints of a joint-space admittance. Detached, the hand mass follows
the flange and exerts no force.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from admitgym.errors import ConfigError
from admitgym.sim.model import EE_RADIUS, MAX_MODE_W_DT

#: Aluminium: Young's modulus (Pa) and density (kg/m^3).
ALUMINIUM_E = 69.0e9
ALUMINIUM_RHO = 2700.0


def pole_mode(radius: float, height: float, E: float = ALUMINIUM_E, rho: float = ALUMINIUM_RHO) -> dict[str, float]:
    """First bending mode at the tip of a clamped solid rod of ``radius`` (m) touched at ``height`` (m) above
    the clamp: static stiffness 3 E I / h^3 (N/m), Rayleigh modal mass 33/140 rho A h (kg), frequency (Hz)."""
    inertia = math.pi * radius**4 / 4.0
    k = 3.0 * E * inertia / height**3
    m = 33.0 / 140.0 * rho * math.pi * radius**2 * height
    return {"stiffness": k, "modal_mass": m, "frequency_hz": math.sqrt(k / m) / (2.0 * math.pi)}


def ee_point(m: mujoco.MjModel, d: mujoco.MjData, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """End-effector sphere centre and the Jacobian column of joint 0 (m/rad) at the link angles q (the first
    entries of qpos; the rest at qpos0; uses d as scratch)."""
    q = np.asarray(q, dtype=float)
    d.qpos[:] = m.qpos0
    d.qpos[: len(q)] = q
    d.qvel[:] = 0
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    jp = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jp, None, 0)
    return d.site_xpos[0].copy(), jp[:, 0].copy()


def place_pole(m: mujoco.MjModel, q0: np.ndarray, cfg: dict[str, Any]) -> dict[str, float]:
    """Move the pole body of ``m`` to touch the end effector at ``world.contact_angle`` and set its bending
    mode (slide along the contact normal; stiffness, damping, modal mass) from ``cfg['world']``.
    Returns the pole's position, the contact height and the mode's frequency."""
    w = cfg["world"]
    bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "pole")
    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "pole_bend")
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
    m.body_pos[bid] = (centre[0], centre[1], 0.0)
    m.geom_pos[gid] = (0.0, 0.0, half)
    m.geom_size[gid, :2] = (radius, half)
    m.jnt_axis[jid] = side * tangent  # the mode's displacement: along the push
    k, c, mass = float(w["pole_stiffness"]), float(w["pole_damping"]), float(w["pole_mass"])
    if k <= 0 or mass <= 0:
        raise ConfigError(f"world.pole_stiffness and world.pole_mass must be > 0, got {k} and {mass}")
    # a mode faster than the physics step resolves is slowed by raising its modal mass to the resolvable
    # limit: below 20 Hz that changes the impedance by w^2 dm, under 2 % of k for the ranges in use
    dt = float(m.opt.timestep)
    resolved = k * (dt / MAX_MODE_W_DT) ** 2
    modal = max(mass, resolved)
    m.jnt_stiffness[jid] = k
    m.dof_damping[m.jnt_dofadr[jid]] = c
    m.body_mass[bid] = modal
    return {
        "pole_x": float(centre[0]),
        "pole_y": float(centre[1]),
        "contact_height": float(p[2]),
        "modal_mass": modal,
        "modal_mass_raised": modal > mass,
        "mode_hz": math.sqrt(k / modal) / (2.0 * math.pi),
        "damping_ratio": c / (2.0 * math.sqrt(k * modal)),
    }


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
    """The scripted person of ``cfg['world']['hand']``: call :meth:`force` (and :meth:`torque`) once per tick.

    :meth:`force` gives the arm's force on the hand mass; ``attached`` says whether the palm holds the flange.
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
        """The arm's force on the hand mass (N, world frame) at time t, hand position p and velocity v."""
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
                if self._grasp is None:  # hold where the hand is, with the arm's force continuous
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
