"""The force estimate of eq. (38): f = dzn_[-F, F](-k_t c + f_g(p_s)).

``current`` c is getActualCurrent (A), ``k_t`` the torque constants (paper: 18, 18, 9.5, 4, 4, 4 Nm/A), f_g the
torque the motors need to hold the arm against gravity at the measured position p_s (Nm), F the dead zone.
Sign: the motor torque is k_t c; with the arm still and no contact it equals f_g, so f = 0; a push on the end
effector in the +q direction makes the motor resist with a negative torque, so f > 0.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: Torque constants the paper estimated for its UR3e, Nm/A.
PAPER_TORQUE_CONSTANTS = (18.0, 18.0, 9.5, 4.0, 4.0, 4.0)


def dead_zone(x: Any, width: Any) -> np.ndarray:
    """dzn_[-F, F](x): 0 inside [-F, F], x - F above, x + F below (eq. 2 of the paper)."""
    x = np.asarray(x, dtype=float)
    width = np.asarray(width, dtype=float)
    return np.where(x > width, x - width, np.where(x < -width, x + width, 0.0))


def force_estimate(current: Any, q: Any, torque_constants: Any, dead_zone_width: Any, gravity: Any) -> np.ndarray:
    """Eq. (38): the external joint torque estimate f (Nm) from the current (A) and gravity torque f_g (Nm).

    ``q`` is the measured position the gravity torque ``gravity`` was evaluated at; it is accepted for
    symmetry with the paper's f_g(p_s) and not used otherwise (pass ``Twin.gravity_torque(q)`` as gravity).
    """
    del q
    f_c = np.asarray(torque_constants, dtype=float) * np.asarray(current, dtype=float)
    return dead_zone(-f_c + np.asarray(gravity, dtype=float), dead_zone_width)
