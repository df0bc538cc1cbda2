"""The emulated controller's state, shared by its RTDE, dashboard and script parts through one object.

:class:`ControllerState` is what a real controller holds between its interfaces: the RTDE registers, the
runtime, robot and safety status the state stream reports, the control script's register offset and speedj
target, the watchdog's count, the physics mode and the event log. :class:`ReceivedStats` is what was received,
for the summary. Every part reads and writes them under ``state.lock``.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any

from admitgym.hardware.emulator.events import EventLog

RUNTIME_STOPPED, RUNTIME_PLAYING, RUNTIME_PAUSED = 1, 2, 4
SAFETY_NORMAL, SAFETY_REDUCED, SAFETY_PROTECTIVE, SAFETY_SAFEGUARD, SAFETY_ROBOT_ESTOP = 1, 2, 3, 5, 7
BIT_NORMAL, BIT_REDUCED, BIT_PROTECTIVE, BIT_SAFEGUARD = 1 << 0, 1 << 1, 1 << 2, 1 << 4
BIT_ROBOT_ESTOP, BIT_ESTOP = 1 << 6, 1 << 7
ROBOT_STATUS_POWER_ON, ROBOT_STATUS_PROGRAM_RUNNING = 1, 2
STOP_DECEL = 10.0  # rad/s^2 for protective/emergency stops and a stopped program
REGISTERS = 48  # int and double registers, input and output each


@dataclass
class ReceivedStats:
    """What the emulator received: each command's count, the speedJ count and times (s of the event log's
    clock), the largest |qd| (rad/s) and acceleration (rad/s^2) of a speedJ, contacts, packets while frozen."""

    commands: dict[int, int] = field(default_factory=dict)
    speedj_count: int = 0
    speedj_first: float | None = None
    speedj_last: float | None = None
    speedj_max_abs: float = 0.0
    speedj_max_accel: float = 0.0
    in_contact: bool = False
    hand_attached: bool = False  # the twin's hand holds the arm
    contacts: int = 0
    frozen_inputs: int = 0


@dataclass(eq=False)
class ControllerState:
    """The controller's shared state (mutable; hold ``lock`` to read or write it from a connection's thread).

    ``v_cmd`` (rad/s) and ``accel`` (rad/s^2) are the speedj the control script executes; ``watchdog_hz`` is
    the minimum input frequency the program set (0: none); ``ticks_since_input`` counts controller cycles
    since the last input package; ``time_s`` is the controller's clock (the ``timestamp`` output).
    """

    physics: Any
    log: EventLog
    frozen: bool = False
    lock: threading.RLock = field(default_factory=threading.RLock)
    stopping: threading.Event = field(default_factory=threading.Event)
    in_int: list[int] = field(default_factory=lambda: [0] * REGISTERS)
    in_double: list[float] = field(default_factory=lambda: [0.0] * REGISTERS)
    out_int: list[int] = field(default_factory=lambda: [0] * REGISTERS)
    out_double: list[float] = field(default_factory=lambda: [0.0] * REGISTERS)
    runtime_state: int = RUNTIME_STOPPED
    robot_status_bits: int = ROBOT_STATUS_POWER_ON
    safety_status_bits: int = BIT_NORMAL
    safety_mode: int = SAFETY_NORMAL
    speed_scaling: float = 1.0
    latency: bool = False
    reg_offset: int = 0
    script: str = ""
    program_t0: float | None = None
    v_cmd: list[float] = field(default_factory=lambda: [0.0] * 6)
    accel: float = 1.4
    watchdog_hz: float = 0.0
    last_input_t: float = 0.0
    ticks_since_input: int = 0
    time_s: float = 0.0
    stats: ReceivedStats = field(default_factory=ReceivedStats)

    def log_time(self) -> float:
        """Seconds since the event log started."""
        return time.monotonic() - self.log.t0

    def playing(self) -> bool:
        return self.runtime_state == RUNTIME_PLAYING

    def braking(self) -> bool:
        """The arm brakes: a stop other than reduced mode, or no program playing."""
        return self.safety_mode not in (SAFETY_NORMAL, SAFETY_REDUCED) or self.runtime_state != RUNTIME_PLAYING

    def wait_while_running(self, sock: Any) -> None:
        """A frozen peer: keep the connection open, answer nothing, until the emulator stops."""
        while not self.stopping.wait(0.1):
            pass
        try:
            sock.close()
        except OSError:
            pass
