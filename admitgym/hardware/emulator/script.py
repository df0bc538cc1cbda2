"""The control script's side: the script port (30003) and the main loop of ur_rtde's ``rtde_control`` program.

:class:`ScriptProgram` loads the script (its int register offset), starts and ends the program, and runs one
cycle of its main-loop handshake: the command register ``input_int_register_{offset}``, the ready/done flag
``output_int_register_{offset}`` (1 ready, 0 executing, 2 done), speedJ, speedStop/stopJ, setWatchdog and
stopScript, and the watchdog that ends the program when the inputs stop.
"""

from __future__ import annotations

import contextlib
import re
import socket
import time

from admitgym.hardware.emulator.physics import PERIOD_S
from admitgym.hardware.emulator.state import (
    ROBOT_STATUS_PROGRAM_RUNNING,
    RUNTIME_PAUSED,
    RUNTIME_PLAYING,
    RUNTIME_STOPPED,
    STOP_DECEL,
    ControllerState,
)

RT_COMMANDS = frozenset({6, 9, 10, 11, 24, 25, 26, 27, 38, 58, *range(66, 72)})
CMD_SPEEDJ, CMD_SPEEDSTOP, CMD_STOPJ, CMD_SET_WATCHDOG, CMD_STOP_SCRIPT = 9, 15, 34, 35, 255
COMMAND_NAMES = {
    1: "moveJ",
    9: "speedJ",
    10: "speedL",
    11: "servoJ",
    15: "speedStop",
    34: "stopJ",
    35: "setWatchdog",
    255: "stopScript",
}
READY, EXECUTING, DONE = 1, 0, 2  # output_int_register_{offset}
_SCRIPT_DEF, _SCRIPT_END = re.compile(r"^def \w+\(\):", re.M), re.compile(r"^end\s*$", re.M)
_REG_OFFSET = re.compile(r"reg_offset_int\s*=\s*(?:#[^\n]*\n)?\s*(\d+)")


class ScriptProgram:
    """ur_rtde's control script as the controller runs it, on the shared :class:`ControllerState`."""

    def __init__(self, state: ControllerState) -> None:
        self.state = state
        self.executing = False  # a non-realtime command is being executed
        self.pending: str | None = None  # "stop": a speedStop/stopJ waits for the arm to stand still

    # ------------------------------------------------------------------ the script port
    def serve(self, sock: socket.socket) -> None:
        """Read the script port until it closes; each complete ``def ...(): ... end`` is loaded and started."""
        buf = ""
        try:
            while not self.state.stopping.is_set():
                chunk = sock.recv(65536)
                if not chunk:
                    break
                buf += chunk.decode(errors="replace")
                if _SCRIPT_DEF.search(buf) and _SCRIPT_END.search(buf):
                    self.load(buf)
                    buf = ""
        except OSError:
            pass
        with contextlib.suppress(OSError):
            sock.close()

    def load(self, text: str) -> None:
        m = _REG_OFFSET.search(text)
        s = self.state
        with s.lock:
            s.reg_offset = int(m.group(1)) if m else 0
            s.script = text
            s.log("script_received", chars=len(text), reg_offset=s.reg_offset)
            self.start()

    # ------------------------------------------------------------------ program state
    def start(self) -> None:
        """(Re)start the program: ready for a command, no speedj, and no watchdog until it sets one."""
        s = self.state
        o = s.reg_offset
        s.runtime_state = RUNTIME_PLAYING
        s.robot_status_bits |= ROBOT_STATUS_PROGRAM_RUNNING
        s.out_int[o + 2] = 0
        s.out_int[o] = READY
        self.executing = False
        self.pending = None
        s.v_cmd = [0.0] * 6
        s.watchdog_hz = 0.0  # a new program has no watchdog until it sets one, as on a real controller
        if s.program_t0 is None:
            s.program_t0 = time.monotonic()
        s.log("program_start")
        started = getattr(s.physics, "program_started", None)
        if started is not None:  # the twin's hand counts its script's time from the first program
            started()

    def end(self, why: str) -> None:
        s = self.state
        if s.runtime_state in (RUNTIME_PLAYING, RUNTIME_PAUSED):  # a paused program's end is logged too
            s.log("program_end", why=why, was="paused" if s.runtime_state == RUNTIME_PAUSED else "playing")
        s.runtime_state = RUNTIME_STOPPED
        s.robot_status_bits &= ~ROBOT_STATUS_PROGRAM_RUNNING
        s.v_cmd = [0.0] * 6
        self.pending = None

    def check_watchdog(self) -> None:
        """End a playing or paused program whose inputs stopped for longer than 1/watchdog_hz; the silence is
        counted in controller cycles, so a stall of this process is not taken for silence."""
        s = self.state
        if s.watchdog_hz > 0 and s.runtime_state in (RUNTIME_PLAYING, RUNTIME_PAUSED):
            if s.ticks_since_input * PERIOD_S > 1.0 / s.watchdog_hz:
                s.log("watchdog_expired", min_frequency=s.watchdog_hz)
                self.end("watchdog")

    # ------------------------------------------------------------------ one cycle of the main loop
    def cycle(self) -> None:
        """One controller cycle of the script's main loop: read the command register, answer on the flag."""
        s = self.state
        o = s.reg_offset
        cmd = s.in_int[o]
        if cmd in RT_COMMANDS:
            if cmd == CMD_SPEEDJ:
                s.v_cmd = list(s.in_double[o : o + 6])
                s.accel = float(s.in_double[o + 6])
            s.out_int[o] = READY
        elif cmd == 0:
            self.executing = False
            s.out_int[o] = READY
        elif cmd == CMD_STOP_SCRIPT:
            s.log("stopScript")
            self.end("stopScript")
        elif not self.executing:
            self.executing = True
            self._execute(cmd)
        if self.pending == "stop" and max(abs(x) for x in s.physics.target_qd) < 1e-9:
            self.pending = None
            s.out_int[o] = DONE

    def _execute(self, cmd: int) -> None:
        """A non-realtime command, once: a stop waits for standstill, anything else is done at once."""
        s = self.state
        o = s.reg_offset
        if cmd in (CMD_SPEEDSTOP, CMD_STOPJ):
            s.v_cmd = [0.0] * 6
            s.accel = float(s.in_double[o]) or STOP_DECEL
            self.pending = "stop"
            s.out_int[o] = EXECUTING
            s.log("speedStop" if cmd == CMD_SPEEDSTOP else "stopJ", deceleration=s.accel)
        elif cmd == CMD_SET_WATCHDOG:
            s.watchdog_hz = float(s.in_double[o])
            s.ticks_since_input = 0
            s.log("watchdog", min_frequency=s.watchdog_hz)
            s.out_int[o] = DONE
        else:
            s.log("command", cmd=cmd, double0=s.in_double[o])
            s.out_int[o] = DONE

    # ------------------------------------------------------------------ what arrives in the command register
    def received(self, recipe: int) -> None:
        """Count the command an input package (recipe id ``recipe``) left in the register; note speedJs."""
        s, st = self.state, self.state.stats
        o = s.reg_offset
        cmd = s.in_int[o]
        st.commands[cmd] = st.commands.get(cmd, 0) + 1
        if st.commands[cmd] == 1 and cmd != 0:
            s.log("command_first_seen", cmd=cmd, name=COMMAND_NAMES.get(cmd, "other"), recipe=recipe)
        if cmd == CMD_SPEEDJ:
            qd = s.in_double[o : o + 6]
            now = s.log_time()
            st.speedj_count += 1
            st.speedj_first = now if st.speedj_first is None else st.speedj_first
            st.speedj_last = now
            st.speedj_max_abs = max(st.speedj_max_abs, max(abs(x) for x in qd))
            st.speedj_max_accel = max(st.speedj_max_accel, s.in_double[o + 6])

    def received_while_frozen(self, values: dict[str, int | float]) -> None:
        """An input package that arrived frozen: logged, never applied (the script sees none of it)."""
        s = self.state
        o = s.reg_offset
        cmd = values.get(f"input_int_register_{o}")
        qd = [values.get(f"input_double_register_{o + i}", 0.0) for i in range(6)] if cmd == CMD_SPEEDJ else None
        s.stats.frozen_inputs += 1
        s.log("input_while_frozen", cmd=cmd, qd=qd)
