"""The UR3e's published figures, in one place (numpy-free; every layer may import it).

Kinematics, masses and centres of mass: Universal Robots, "DH parameters for calculations of kinematics and
dynamics" (UR3e), standard DH: joint i rotates about the z axis of DH frame i-1; the centre of mass of link i is
given in DH frame i. Limits: the UR3e's technical specification as quoted in ``shared/UR3E.md``.
"""

from __future__ import annotations

import math

#: Joint names, base to flange.
JOINT_NAMES = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
#: Standard DH parameters: a (m), d (m), alpha (rad).
DH_A = (0.0, -0.24355, -0.2132, 0.0, 0.0, 0.0)
DH_D = (0.15185, 0.0, 0.0, 0.13105, 0.08535, 0.0921)
DH_ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
#: Link masses (kg) and centres of mass in the DH link frames (m).
LINK_MASS = (1.98, 3.4445, 1.437, 0.871, 0.805, 0.261)
LINK_COM = ((0.0, -0.02, 0.0), (0.13, 0.0, 0.1157), (0.05, 0.0, 0.0238), (0.0, 0.0, 0.01), (0.0, 0.0, 0.01),
            (0.0, 0.0, -0.02))  # fmt: skip
#: Joint torque caps by joint size (2, 2, 1, 0, 0, 0), Nm.
TORQUE_LIMITS = (56.0, 56.0, 28.0, 12.0, 12.0, 12.0)
#: Joint speed limits, rad/s: pi for base, shoulder and elbow, 2 pi for the wrists.
SPEED_LIMITS = (math.pi, math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)
#: Joint position range, rad.
JOINT_LIMITS = tuple((-2 * math.pi, 2 * math.pi) for _ in range(6))
#: The control period of the RTDE interface at 500 Hz, s.
PERIOD_S = 0.002
