"""The UR3e MJCF, built from the published DH parameters (UR3E.md), and the scene around it.

Kinematics and masses: Universal Robots, "DH parameters for calculations of kinematics and dynamics" (UR3e).
Each joint i rotates about the z axis of DH frame i-1; DH frame i sits at (a_i, 0, d_i) in the joint's rotating
frame, turned by alpha_i about x. The link's centre of mass is given in DH frame i.

Inertia tensors: UR publishes none. The model uses the cylinder approximation that UR3E.md allows: each link
is a solid cylinder of its published mass, radius ``LINK_RADIUS[i]``, along the segment from its joint to the
next frame (length at least 0.08 m), centred on the published centre of mass. The ROS 2 measured tensors are
expressed in URDF frames that differ from the DH frames; they are not used. The reflected rotor inertia
(``armature``) dominates the joint inertia of a geared arm and is a parameter; its defaults are estimates
(unverified; see docs/twin.md).

Joints. With ``gear_stiffness`` > 0 for a joint, the joint is a two-mass system: a rotor body (the motor and
the harmonic drive's wave generator, its inertia reflected through the gear as ``armature``) on a hinge of its
own, coupled to the link's hinge by a fixed tendon (length q_rotor - q_link) whose ``stiffness`` and
``damping`` are the gear's torsional stiffness (Nm/rad) and damping (Nm s/rad). The servo's actuator and the
joint friction (``frictionloss`` Coulomb, ``damping`` viscous) act on the rotor; actual_q is the link angle.
With ``gear_stiffness`` 0 the joint is rigid and the armature, friction and actuator sit on the link hinge.
The link hinges come first in qpos/qvel (indices 0-5) whatever else the scene holds.

Gravity feed-forward: MuJoCo's gravity compensation acts on the link hinges (``actuatorgravcomp``). The
reported motor torque is the rotor actuator's torque plus that compensation. Under a linear gear this equals
a motor that carries gravity through the gear up to a static gear deflection of g(q)/K (<= 0.5 mrad for the
UR3e's sizes), which the position loop does not see (the loop closes on the rotor).

Pole. A body on a slide joint (its first bending mode: modal mass ``pole_mass``, stiffness and damping set
by :func:`admitgym.sim.world.place_pole`), touched through a stiff contact.

Hand. With ``hand`` true, a point mass (the hand and forearm's effective mass) hangs from the flange on three
slide joints whose stiffness and damping are the palm's (set at run time by the twin); the arm's own
impedance acts between the hand and a scripted anchor (:mod:`admitgym.sim.world`).

Collision: only the end-effector sphere collides, and only with the pole (contype/conaffinity), so that
MuJoCo spends no time on self-collision of links the servo holds apart.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from admitgym.ur3e import DH_A, DH_ALPHA, DH_D, JOINT_NAMES, LINK_COM, LINK_MASS, TORQUE_LIMITS

LINK_RADIUS = (0.06, 0.054, 0.045, 0.04, 0.04, 0.04)

#: Reflected rotor inertia, kg m^2 (estimates: rotor inertia times the square of a ~100:1 gear ratio).
#: The nominal joint values below are the centres of the ranges in configs/twin/ensemble.yaml, which gives
#: the reasoning and sources; docs/twin.md discusses them. They are starting points, not identifications.
ARMATURE = (0.4, 0.4, 0.15, 0.04, 0.04, 0.04)
#: Harmonic-drive torsional stiffness, Nm/rad (catalogue figures of strain-wave gears of these torque sizes).
#: Wrists 2 and 3 are rigid (0): their links are so light (2e-3 and 3e-4 kg m^2) that the rotor-link mode
#: sits at 180-590 Hz, above what the 0.5 ms physics step resolves (see :data:`MAX_MODE_W_DT`) and far above
#: the servo's band, so their compliance cannot show where the 15 Hz high-pass looks.
GEAR_STIFFNESS = (2.0e4, 2.0e4, 1.0e4, 3.0e3, 0.0, 0.0)
#: The largest w * dt of an explicitly integrated spring mode (rotor-link gear mode, the pole's bending mode)
#: that the twin accepts: semi-implicit Euler is stable below 2 but loses accuracy and, coupled to the
#: servo and the contact, stability well before (seen: divergence at w dt = 1.5-1.9).
MAX_MODE_W_DT = 0.7
#: Damping across the gear, Nm s/rad (a few percent of critical for the rotor-link mode).
GEAR_DAMPING = (5.0, 5.0, 2.0, 0.5, 0.5, 0.5)
#: Coulomb friction at the joint (motor and gear), Nm (scaled from UR5 identifications by torque size).
COULOMB_FRICTION = (2.0, 2.0, 1.0, 0.4, 0.4, 0.4)
#: Viscous friction at the joint, Nm s/rad.
VISCOUS_FRICTION = (2.0, 2.0, 1.0, 0.3, 0.3, 0.3)
#: The flange sphere that touches the pole and where the hand grasps, m.
EE_RADIUS = 0.03

DEFAULTS: dict[str, Any] = {
    "timestep": 0.0005,
    "armature": ARMATURE,
    "damping": (0.0,) * 6,
    "frictionloss": (0.0,) * 6,
    "torque_limits": TORQUE_LIMITS,
    "payload": 0.0,  # kg at the flange
    "pole": True,
    "pole_pos": (0.3, -0.2),  # (x, y) of the pole axis in the base frame, m
    "pole_radius": 0.0125,  # 25 mm aluminium rod
    "pole_solref": (0.002, 1.0),  # MuJoCo standard form of the stiff pole contact (time constant s, damping ratio)
    "pole_solimp": (0.99, 0.99, 0.001, 0.5, 2.0),
    "pole_mass": 0.1,  # kg, modal mass of the pole's first bending mode (world.py sets it from the scenario)
    "gear_stiffness": (0.0,) * 6,  # Nm/rad; 0: a rigid joint (no rotor body)
    "gear_damping": (0.0,) * 6,  # Nm s/rad
    "hand": False,
    "gravity": True,
}


def _rot_x(alpha: float) -> np.ndarray:
    c, s = math.cos(alpha), math.sin(alpha)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _quat_x(alpha: float) -> str:
    return f"{math.cos(alpha / 2):.12g} {math.sin(alpha / 2):.12g} 0 0"


def _fmt(v: Any) -> str:
    return " ".join(f"{float(x):.12g}" for x in np.ravel(v))


def _cylinder_inertia(mass: float, radius: float, axis: np.ndarray, length: float) -> np.ndarray:
    """Full inertia tensor (about the centre of mass) of a solid cylinder along ``axis``."""
    axis = axis / np.linalg.norm(axis)
    i_ax = 0.5 * mass * radius**2
    i_tr = mass * (3 * radius**2 + length**2) / 12.0
    return i_tr * np.eye(3) + (i_ax - i_tr) * np.outer(axis, axis)


def _vec6(name: str, value: Any) -> tuple[float, ...]:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (6,))
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return tuple(float(x) for x in arr)


def build_mjcf(**overrides: Any) -> str:
    """The MJCF text of the scene: floor, UR3e with a flange sphere, optionally the pole. See ``DEFAULTS``."""
    unknown = set(overrides) - set(DEFAULTS)
    if unknown:
        raise ValueError(f"unknown model option(s) {sorted(unknown)}; known: {sorted(DEFAULTS)}")
    o = {**DEFAULTS, **overrides}
    arm = _vec6("armature", o["armature"])
    damp = _vec6("damping", o["damping"])
    fric = _vec6("frictionloss", o["frictionloss"])
    tau = _vec6("torque_limits", o["torque_limits"])
    gear_k = _vec6("gear_stiffness", o["gear_stiffness"])
    gear_c = _vec6("gear_damping", o["gear_damping"])
    if min(gear_k) < 0 or min(gear_c) < 0:
        raise ValueError(f"gear_stiffness and gear_damping must be >= 0, got {gear_k} and {gear_c}")
    payload = float(o["payload"])
    body_xml = []
    close = []
    tendons: list[str] = []
    for i in range(6):
        a, d, al = DH_A[i], DH_D[i], DH_ALPHA[i]
        R = _rot_x(al)
        p = np.array([a, 0.0, d])
        com = p + R @ np.asarray(LINK_COM[i], dtype=float)
        seg = p if np.linalg.norm(p) > 1e-9 else np.array([0.0, 0.0, 0.05])
        length = max(float(np.linalg.norm(seg)), 0.08)
        inertia = _cylinder_inertia(LINK_MASS[i], LINK_RADIUS[i], seg, length)
        full = (inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2])
        indent = "  " * (i + 2)
        pos = "0 0 0" if i == 0 else f"{_fmt([DH_A[i - 1], 0, DH_D[i - 1]])}"
        quat = "1 0 0 0" if i == 0 else _quat_x(DH_ALPHA[i - 1])
        r = LINK_RADIUS[i] * 0.8
        flexible = gear_k[i] > 0
        if flexible:  # the link hinge is passive; armature, friction and the actuator sit on the rotor
            jattr = f'armature="0" damping="0" frictionloss="0" actuatorfrcrange="{-tau[i]:.9g} {tau[i]:.9g}"'
        else:
            jattr = (
                f'armature="{arm[i]:.9g}" damping="{damp[i]:.9g}" frictionloss="{fric[i]:.9g}" '
                f'actuatorfrcrange="{-tau[i]:.9g} {tau[i]:.9g}"'
            )
        body_xml.append(
            f'{indent}<body name="link{i}" pos="{pos}" quat="{quat}" gravcomp="1">\n'
            f'{indent}  <joint name="{JOINT_NAMES[i]}" axis="0 0 1" range="{-2 * math.pi} {2 * math.pi}" '
            f'{jattr} actuatorgravcomp="true"/>\n'
            f'{indent}  <inertial pos="{_fmt(com)}" mass="{LINK_MASS[i]}" fullinertia="{_fmt(full)}"/>\n'
            f'{indent}  <geom type="capsule" fromto="0 0 0 {_fmt(seg)}" size="{r:.4g}" class="link"/>'
        )
        rotor = ""
        if flexible:  # after the link's subtree, so that the six link hinges come first in qpos
            rotor = (
                f'\n{indent}<body name="rotor{i}" pos="{pos}" quat="{quat}" gravcomp="1">\n'
                f'{indent}  <joint name="rotor_{JOINT_NAMES[i]}" axis="0 0 1" armature="{arm[i]:.9g}" '
                f'damping="{damp[i]:.9g}" frictionloss="{fric[i]:.9g}" '
                f'actuatorfrcrange="{-tau[i]:.9g} {tau[i]:.9g}"/>\n'
                f'{indent}  <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>\n'
                f"{indent}</body>"
            )
            tendons.append(
                f'    <fixed name="gear{i}" stiffness="{gear_k[i]:.9g}" damping="{gear_c[i]:.9g}" springlength="0">'
                f'<joint joint="rotor_{JOINT_NAMES[i]}" coef="1"/><joint joint="{JOINT_NAMES[i]}" coef="-1"/></fixed>'
            )
        close.append(f"{indent}</body>{rotor}")
    indent = "  " * 8
    ee_mass = 0.01 + payload
    hand = ""
    if o["hand"]:  # the hand's mass on three slides from the sphere centre (palm stiffness set by the twin)
        hand = (
            f'{indent}  <body name="hand" pos="0 0 0.03" gravcomp="1">\n'
            + "".join(
                f'{indent}    <joint name="hand_{ax}" type="slide" axis="{v}" stiffness="0" damping="0"/>\n'
                for ax, v in (("x", "1 0 0"), ("y", "0 1 0"), ("z", "0 0 1"))
            )
            + f'{indent}    <inertial pos="0 0 0" mass="1.5" diaginertia="1e-4 1e-4 1e-4"/>\n'
            f"{indent}  </body>\n"
        )
    body_xml.append(
        f'{indent}<body name="ee" pos="{_fmt([DH_A[5], 0, DH_D[5]])}" quat="{_quat_x(DH_ALPHA[5])}" gravcomp="1">\n'
        f'{indent}  <inertial pos="0 0 0.03" mass="{ee_mass:.9g}" diaginertia="1e-5 1e-5 1e-5"/>\n'
        f'{indent}  <geom name="ee" type="sphere" pos="0 0 0.03" size="{EE_RADIUS}" contype="1" '
        f'conaffinity="0" condim="1" rgba="0.9 0.5 0.1 1"/>\n'
        f'{indent}  <site name="ee" pos="0 0 0.03"/>\n'
        f"{hand}"
        f"{indent}</body>"
    )
    pole = ""
    if o["pole"]:  # after the arm, so that its slide comes after the arm's hinges in qpos
        px, py = (float(x) for x in o["pole_pos"])
        pole = (
            f'    <body name="pole" pos="{px} {py} 0">\n'
            f'      <joint name="pole_bend" type="slide" axis="1 0 0" stiffness="1e5" damping="0"/>\n'
            f'      <inertial pos="0 0 0.3" mass="{float(o["pole_mass"]):.9g}" diaginertia="1e-5 1e-5 1e-5"/>\n'
            f'      <geom name="pole" type="capsule" fromto="0 0 0 0 0 0.6" '
            f'size="{float(o["pole_radius"])}" contype="0" conaffinity="1" condim="1" priority="1" '
            f'solref="{_fmt(o["pole_solref"])}" solimp="{_fmt(o["pole_solimp"])}" rgba="0.75 0.75 0.8 1"/>\n'
            f"    </body>\n"
        )
    # the servo per joint: an integrator actuator whose activation is the target position q_r (integrating the
    # target velocity v_r continuously, physics step by physics step) with the PD law as its gain and bias,
    # and a velocity feed-forward kv v_r; the twin sets both controls to v_r and the gains from the inertia
    driven = [("rotor_" if gear_k[i] > 0 else "") + JOINT_NAMES[i] for i in range(6)]
    servo = [
        f'    <general name="servo{i}" joint="{driven[i]}" dyntype="integrator" actearly="true" gaintype="fixed" '
        f'gainprm="1" biastype="affine" biasprm="0 -1 -0.1"/>'
        for i in range(6)
    ]
    feed = [f'    <general name="servo_ff{i}" joint="{driven[i]}" gaintype="fixed" gainprm="0.1"/>' for i in range(6)]
    actuators = "\n".join(servo + feed)
    tendon = f"  <tendon>\n{chr(10).join(tendons)}\n  </tendon>\n" if tendons else ""
    grav = "0 0 -9.81" if o["gravity"] else "0 0 0"
    return f"""<mujoco model="ur3e_twin">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{float(o["timestep"]):.9g}" integrator="implicitfast" jacobian="dense" gravity="{grav}">
    <flag energy="disable"/>
  </option>
  <default>
    <default class="link"><geom contype="0" conaffinity="0" rgba="0.6 0.65 0.7 1" density="0"/></default>
  </default>
  <worldbody>
    <light pos="0 0 2" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="1 1 0.01" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
    <body name="base">
{chr(10).join(body_xml)}
{chr(10).join(reversed(close))}
    </body>
{pole}  </worldbody>
{tendon}  <actuator>
{actuators}
  </actuator>
</mujoco>
"""


def load_model(**overrides: Any) -> mujoco.MjModel:
    """The ``mujoco.MjModel`` of the scene (default: UR3e, floor and pole). Options: see ``DEFAULTS``."""
    return mujoco.MjModel.from_xml_string(build_mjcf(**overrides))
