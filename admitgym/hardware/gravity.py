"""UR3e gravity torques from the published DH parameters, link masses and centres of mass (numpy only).

``gravity_torques(q)`` is f_g(p) of eq. (38): the torque each motor needs to hold the arm still against
gravity at joint angles ``q`` (rad), in Nm, with the base's z axis pointing up. The model is the standard-DH
chain of Universal Robots' "DH parameters for calculations of kinematics and dynamics" with the six link
masses and centres of mass (in each link's DH frame) of that table; no payload unless one is given.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from admitgym.ur3e import DH_A, DH_ALPHA, DH_D, LINK_COM, LINK_MASS

GRAVITY = 9.81


class GravityModel:
    """f_g(q) for the UR3e, optionally with a payload (kg) at a centre of mass in the flange frame (m)."""

    def __init__(
        self,
        masses: Sequence[float] = LINK_MASS,
        coms: Sequence[Sequence[float]] = LINK_COM,
        payload_kg: float = 0.0,
        payload_com: Sequence[float] = (0.0, 0.0, 0.0),
        g: float = GRAVITY,
    ) -> None:
        self.masses = [float(m) for m in masses]
        self.coms = [tuple(float(x) for x in c) for c in coms]
        if payload_kg:
            # fold the payload into the last link's mass and centre of mass
            m6 = self.masses[5]
            mt = m6 + float(payload_kg)
            self.coms[5] = tuple((m6 * a + float(payload_kg) * b) / mt for a, b in zip(self.coms[5], payload_com))
            self.masses[5] = mt
        self.g = float(g)
        self._ca = [math.cos(a) for a in DH_ALPHA]
        self._sa = [math.sin(a) for a in DH_ALPHA]

    def __call__(self, q: Sequence[float]) -> np.ndarray:
        """Holding torques (6,), Nm, at joint angles ``q`` (6,), rad."""
        return np.array(self.torques(q))

    def torques(self, q: Sequence[float]) -> list[float]:
        """Holding torques as a list of six floats (the unrolled arithmetic behind ``__call__``)."""
        cos, sin = math.cos, math.sin
        # frame i: rotation columns x=(r00,r10,r20), y=(r01,r11,r21), z=(r02,r12,r22), origin (ox,oy,oz)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
        ox = oy = oz = 0.0
        zs, os_, cs = [], [], []
        for i in range(6):
            zs.append((r02, r12))
            os_.append((ox, oy))
            ct, st = cos(q[i]), sin(q[i])
            ca, sa, a, d = self._ca[i], self._sa[i], DH_A[i], DH_D[i]
            # link transform rows: (ct, -st ca, st sa | a ct), (st, ct ca, -ct sa | a st), (0, sa, ca | d)
            px, py = a * ct, a * st
            ox, oy, oz = (ox + r00 * px + r01 * py + r02 * d, oy + r10 * px + r11 * py + r12 * d,
                          oz + r20 * px + r21 * py + r22 * d)  # fmt: skip
            b01, b02, b11, b12 = -st * ca, st * sa, ct * ca, -ct * sa
            r00, r01, r02 = r00 * ct + r01 * st, r00 * b01 + r01 * b11 + r02 * sa, r00 * b02 + r01 * b12 + r02 * ca
            r10, r11, r12 = r10 * ct + r11 * st, r10 * b01 + r11 * b11 + r12 * sa, r10 * b02 + r11 * b12 + r12 * ca
            r20, r21, r22 = r20 * ct + r21 * st, r20 * b01 + r21 * b11 + r22 * sa, r20 * b02 + r21 * b12 + r22 * ca
            cx, cy, cz = self.coms[i]
            m = self.masses[i]
            cs.append((m, ox + r00 * cx + r01 * cy + r02 * cz, oy + r10 * cx + r11 * cy + r12 * cz))
        out = []
        g = self.g
        for j in range(6):
            zx, zy = zs[j]
            jx, jy = os_[j]
            s = 0.0
            for i in range(j, 6):
                m, x, y = cs[i]
                # z-component of z_j x (c_i - o_j), times m_i g: the torque that holds link i's weight
                s += m * (zx * (y - jy) - zy * (x - jx))
            out.append(g * s)
        return out


_DEFAULT = GravityModel()


def gravity_torques(q: Sequence[float]) -> np.ndarray:
    """f_g(q) of eq. (38) with the UR3e's published masses and no payload, Nm (6,)."""
    return _DEFAULT(q)
