"""The emulated arm's own figures, which differ from what the runner assumes, so that the force estimate's bias
is exercised: torque constants 3-6 % off the paper's (which profiles use), an unknown payload, current offsets."""

from __future__ import annotations

#: The emulated arm's torque constants, Nm/A: 3-6 % off the paper's (which profiles use), either way.
EMULATED_TORQUE_CONSTANTS = (18.9, 17.1, 9.9, 4.2, 3.8, 4.2)
#: A payload at the flange that the runner's gravity model does not know of (kg, centre of mass in m).
EMULATED_PAYLOAD_KG, EMULATED_PAYLOAD_COM = 0.3, (0.0, 0.0, 0.03)
#: Current sensor offsets, A.
EMULATED_CURRENT_OFFSET = (0.02, -0.02, 0.02, 0.01, -0.01, 0.01)
