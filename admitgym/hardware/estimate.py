"""The external-torque estimate of eq. (38): f = dzn_[-F,F](-k_t c + f_g(p_s)).

``c`` is ``getActualCurrent`` (A), ``p_s`` is ``getActualQ`` (rad), k_t the torque constants (Nm/A) and f_g
the holding torque against gravity (:mod:`admitgym.hardware.gravity`). With the arm still and nothing
touching it, f is zero; a push in +q gives f > 0. The dead zone F (Nm) removes noise and the inertial part.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from admitgym.hardware.gravity import GravityModel


def dead_zone(x: float, width: float) -> float:
    """dzn_[-F,F](x): zero inside [-F, F], shifted towards zero by F outside."""
    if x > width:
        return x - width
    if x < -width:
        return x + width
    return 0.0


class ForceEstimator:
    """Eq. (38) for the controlled joints of a UR3e.

    ``torque_constants``: six values, Nm/A, per robot joint. ``joints``: the robot joint indices whose
    estimate is wanted. ``dead_zones``: F per controlled joint, Nm.
    """

    def __init__(
        self,
        torque_constants: Sequence[float],
        joints: Sequence[int],
        dead_zones: Sequence[float],
        gravity: GravityModel | None = None,
    ) -> None:
        if len(torque_constants) != 6:
            raise ValueError(f"torque_constants must have 6 values, got {len(torque_constants)}")
        if len(dead_zones) != len(joints):
            raise ValueError(f"dead_zones must have one value per controlled joint ({len(joints)})")
        self.kt = [float(k) for k in torque_constants]
        self.joints = [int(j) for j in joints]
        self.F = [float(x) for x in dead_zones]
        self.gravity = gravity or GravityModel()
        self.raw: list[float] = [0.0] * len(self.joints)  # -k_t c + f_g before the dead zone

    def __call__(self, q: Sequence[float], current: Sequence[float]) -> list[float]:
        """f (Nm) per controlled joint from actual q (rad, 6) and actual current (A, 6)."""
        fg = self.gravity.torques(q)
        raw = [-self.kt[j] * current[j] + fg[j] for j in self.joints]
        self.raw = raw
        return [dead_zone(r, w) for r, w in zip(raw, self.F)]


def finite(values: Sequence[float]) -> bool:
    """True when every value is a finite float."""
    return all(math.isfinite(v) for v in values)
