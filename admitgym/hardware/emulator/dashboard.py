"""The dashboard server (port 29999): one line in, one line out, from a table of commands.

Commands are matched case-insensitively after stripping; a command not in :data:`COMMANDS` gets the
controller's ``could not understand: '<command>'``. ``stop`` ends the program and ``play`` restarts the
loaded script (:class:`~admitgym.hardware.emulator.script.ScriptProgram`).
"""

from __future__ import annotations

import contextlib
import socket
from collections.abc import Callable

from admitgym.hardware.emulator.script import ScriptProgram
from admitgym.hardware.emulator.state import RUNTIME_PLAYING, ControllerState

POLYSCOPE = "URSoftware 5.11.0.108249 (Jun 14 2021)"
SERIAL = "20205500000"
WELCOME = b"Connected: Universal Robots Dashboard Server\n"
#: what the client sends (ur_rtde 1.6.5's constructor and stopScript, the runner's independent stop); see the
#: project's RTDE protocol notes, section 3
COMMANDS_SENT_BY_UR_RTDE = ("PolyscopeVersion", "get serial number", "is in remote control", "stop")
SAFETY_NAMES = {1: "NORMAL", 2: "REDUCED", 3: "PROTECTIVE_STOP", 5: "SAFEGUARD_STOP", 7: "ROBOT_EMERGENCY_STOP"}


class Dashboard:
    """The dashboard's replies on the shared state; ``reply(command)`` answers one line."""

    def __init__(self, state: ControllerState, program: ScriptProgram) -> None:
        self.state = state
        self.program = program
        #: lower-case command -> handler returning the reply line (without its newline)
        self.commands: dict[str, Callable[[], str]] = {
            "polyscopeversion": lambda: POLYSCOPE,
            "get serial number": lambda: SERIAL,
            "is in remote control": lambda: "true",
            "stop": self._stop,
            "play": self._play,
            "robotmode": lambda: "Robotmode: RUNNING",
            "safetystatus": self._safety_status,
            "safetymode": self._safety_status,
            "programstate": self._program_state,
            "running": self._running,
            "quit": lambda: "Disconnected",
            "power on": lambda: "Powering on",
            "brake release": lambda: "Brake releasing",
            "unlock protective stop": lambda: "Protective stop releasing",
            "close safety popup": lambda: "closing popup",
            "close popup": lambda: "closing popup",
        }

    def reply(self, command: str) -> str:
        """The reply to one command line (already stripped), logged as received."""
        self.state.log("dashboard", command=command)
        handler = self.commands.get(command.lower())
        if handler is None:
            return f"could not understand: '{command}'"
        with self.state.lock:
            return handler()

    def serve(self, sock: socket.socket) -> None:
        """Greet, then answer each line until the peer closes or the emulator stops."""
        try:
            sock.sendall(WELCOME)
            buf = b""
            while not self.state.stopping.is_set():
                chunk = sock.recv(4096)
                if not chunk:
                    break
                buf += chunk
                while b"\n" in buf:
                    line, buf = buf.split(b"\n", 1)
                    reply = self.reply(line.decode(errors="replace").strip())
                    sock.sendall(reply.encode() + b"\n")
        except OSError:
            pass
        with contextlib.suppress(OSError):
            sock.close()

    def _stop(self) -> str:
        self.program.end("dashboard stop")
        return "Stopped"

    def _play(self) -> str:
        if self.state.script:
            self.program.start()
            return "Starting program"
        return "Failed to execute: play"

    def _safety_status(self) -> str:
        return "Safetystatus: " + SAFETY_NAMES[self.state.safety_mode]

    def _program_state(self) -> str:
        return ("PLAYING" if self.state.runtime_state == RUNTIME_PLAYING else "STOPPED") + " rtde_control"

    def _running(self) -> str:
        return f"Program running: {str(self.state.runtime_state == RUNTIME_PLAYING).lower()}"
