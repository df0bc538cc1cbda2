"""A UR e-Series controller on loopback for the unmodified ur_rtde client: RTDE, dashboard, script port.

:class:`Emulator` listens on RTDE (30004), the dashboard (29999) and the script port (30003) of one loopback
address, answers the RTDE handshake, streams the output recipes at 500 Hz, and runs the main-loop handshake of
ur_rtde's control script (the command register, ready/done flags) with speedJ, speedStop and stopScript
driving a physics mode (:mod:`admitgym.hardware.emulator.physics`). Everything it receives goes to an event
log (:mod:`admitgym.hardware.emulator.events`).
"""

from __future__ import annotations

import contextlib
import ipaddress
import re
import socket
import struct
import threading
import time
from collections import deque
from collections.abc import Sequence
from typing import Any

from admitgym.errors import ConfigError
from admitgym.hardware.emulator import protocol as P
from admitgym.hardware.emulator.events import EventLog
from admitgym.hardware.emulator.faults import Fault
from admitgym.hardware.emulator.physics import PERIOD_S

RTDE_PORT, DASHBOARD_PORT, SCRIPT_PORT = 30004, 29999, 30003
VERSION = (5, 11, 0, 108249)
POLYSCOPE = "URSoftware 5.11.0.108249 (Jun 14 2021)"
SERIAL = "20205500000"

RUNTIME_STOPPED, RUNTIME_PLAYING, RUNTIME_PAUSED = 1, 2, 4
SAFETY_NORMAL, SAFETY_REDUCED, SAFETY_PROTECTIVE, SAFETY_SAFEGUARD, SAFETY_ROBOT_ESTOP = 1, 2, 3, 5, 7
BIT_NORMAL, BIT_REDUCED, BIT_PROTECTIVE, BIT_SAFEGUARD = 1 << 0, 1 << 1, 1 << 2, 1 << 4
BIT_ROBOT_ESTOP, BIT_ESTOP = 1 << 6, 1 << 7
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
STOP_DECEL = 10.0  # rad/s^2 for protective/emergency stops and a stopped program


def check_loopback(host: str) -> str:
    """``host`` if it is a loopback address (127.0.0.0/8 or localhost); ConfigError otherwise."""
    name = "127.0.0.1" if host == "localhost" else host
    try:
        ok = ipaddress.ip_address(name).is_loopback and ipaddress.ip_address(name).version == 4
    except ValueError:
        ok = False
    if not ok:
        raise ConfigError(f"--host {host}: the emulator listens on IPv4 loopback addresses (127.x.y.z) only")
    return name


def _recv_exact(sock: socket.socket, n: int) -> bytes:
    buf = b""
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            raise ConnectionError("closed")
        buf += chunk
    return buf


class _RtdeConn:
    def __init__(self, sock: socket.socket, index: int) -> None:
        self.sock = sock
        self.index = index
        self.lock = threading.Lock()
        self.outputs: list[tuple[list[str], list[str], struct.Struct]] = []
        self.inputs: list[tuple[list[str], list[str], struct.Struct]] = []
        self.streaming = False
        self.closed = False
        self.handoff = False  # after START the main loop reads this connection, before every cycle
        self.buf = b""

    def send(self, data: bytes) -> None:
        with self.lock:
            if not self.closed:
                self.sock.sendall(data)

    def close(self) -> None:
        with self.lock:
            self.closed = True
            with contextlib.suppress(OSError):
                self.sock.shutdown(socket.SHUT_RDWR)
            with contextlib.suppress(OSError):
                self.sock.close()


class Emulator:
    """The emulated controller; ``start()``, then ``run()`` blocks until ``duration_s`` or ``stop()``."""

    def __init__(
        self,
        host: str,
        physics: Any,
        faults: Sequence[Fault] = (),
        duration_s: float = 60.0,
        event_log: str | None = None,
        latency_s: float = 0.01,
        speed_scaling: float = 0.5,
    ) -> None:
        self.host = check_loopback(host)
        self.physics = physics
        self.faults = sorted(faults, key=lambda f: f.at_s)
        self.duration_s = float(duration_s)
        self.log = EventLog(event_log)
        self.latency_cycles = max(1, round(latency_s / PERIOD_S))
        self.fault_speed_scaling = float(speed_scaling)
        self.speed_scaling = 1.0
        self.frozen_inputs = 0
        self._stop = threading.Event()
        self._lock = threading.RLock()
        self.in_int = [0] * 48
        self.in_double = [0.0] * 48
        self.out_int = [0] * 48
        self.out_double = [0.0] * 48
        self.runtime_state = RUNTIME_STOPPED
        self.robot_status_bits = 1  # power on
        self.safety_status_bits = BIT_NORMAL
        self.safety_mode = SAFETY_NORMAL
        self.reg_offset = 0
        self.executing = False
        self.pending: str | None = None
        self.v_cmd = [0.0] * 6
        self.accel = 1.4
        self.program_t0: float | None = None
        self.frozen = any(f.kind == "freeze" and f.at_s == 0 for f in self.faults)
        self.latency = False
        self.watchdog_hz = 0.0
        self.last_input_t = 0.0
        self.ticks_since_input = 0
        self.conns: list[_RtdeConn] = []
        self.other_socks: list[socket.socket] = []
        self._listeners: list[socket.socket] = []
        self._delayed: deque = deque()
        self.time_s = 0.0
        self.script = ""
        # what was received, for the summary
        self.commands: dict[int, int] = {}
        self.speedj_count = 0
        self.speedj_first = self.speedj_last = None
        self.speedj_max_abs = 0.0
        self.speedj_max_accel = 0.0
        self.in_contact = False
        self.contacts = 0

    # ------------------------------------------------------------------ sockets
    def start(self) -> None:
        for port, handler in ((RTDE_PORT, self._rtde), (DASHBOARD_PORT, self._dashboard), (SCRIPT_PORT, self._script)):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind((self.host, port))
            except OSError as exc:
                s.close()
                self.close()
                raise ConfigError(f"cannot listen on {self.host}:{port} ({exc.strerror})") from None
            s.listen(8)
            s.settimeout(0.2)
            self._listeners.append(s)
            threading.Thread(target=self._accept, args=(s, handler), daemon=True).start()
        self.log("listening", host=self.host, ports=[RTDE_PORT, DASHBOARD_PORT, SCRIPT_PORT],
                 faults=[f"{f.kind}@{f.at_s}" for f in self.faults])  # fmt: skip

    def _accept(self, listener: socket.socket, handler) -> None:
        while not self._stop.is_set():
            try:
                sock, _ = listener.accept()
            except TimeoutError:
                continue
            except OSError:
                return
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
            sock.settimeout(None)
            threading.Thread(target=handler, args=(sock,), daemon=True).start()

    def _wait_frozen(self, sock: socket.socket) -> None:
        """A frozen peer: keep the connection open, answer nothing, until the emulator stops."""
        while not self._stop.wait(0.1):
            pass
        with contextlib.suppress(OSError):
            sock.close()

    # ------------------------------------------------------------------ RTDE
    def _rtde(self, sock: socket.socket) -> None:
        if self.frozen:
            self.log("rtde_connect_frozen")
            return self._wait_frozen(sock)
        conn = _RtdeConn(sock, len(self.conns))
        with self._lock:
            self.conns.append(conn)
        self.log("rtde_connect", conn=conn.index)
        try:
            while not self._stop.is_set():
                size, kind = P.HEADER.unpack(_recv_exact(sock, 3))
                payload = _recv_exact(sock, size - 3) if size > 3 else b""
                if self.frozen:
                    continue
                self._rtde_message(conn, kind, payload)
                if kind == P.START:
                    # from now on the main loop reads the inputs before each cycle, in order with the cycles
                    # (a reader thread could lag behind the loop by several cycles on a loaded machine)
                    sock.setblocking(False)
                    conn.handoff = True
                    return
        except (ConnectionError, OSError):
            pass
        conn.close()
        self.log("rtde_disconnect", conn=conn.index)

    def _drain_inputs(self) -> None:
        """Read and handle every message that has arrived on the streaming connections (main loop). Frozen, the
        messages are read and logged but not applied: the control script sees none of them."""
        for c in self.conns:
            if not c.handoff or c.closed:
                continue
            closed = False
            try:
                while True:
                    chunk = c.sock.recv(65536)
                    if not chunk:
                        closed = True
                        break
                    c.buf += chunk
            except (BlockingIOError, InterruptedError):
                pass
            except (ConnectionError, OSError):
                closed = True
            buf = c.buf
            while len(buf) >= 3:
                size, kind = P.HEADER.unpack_from(buf)
                if size < 3 or len(buf) < size:
                    break
                payload, buf = buf[3:size], buf[size:]
                if self.frozen:
                    self._frozen_message(c, kind, payload)
                else:
                    self._rtde_message(c, kind, payload)
            c.buf = buf
            if closed:  # what arrived before the close was handled above
                c.close()
                self.log("rtde_disconnect", conn=c.index)

    def _frozen_message(self, conn: _RtdeConn, kind: int, payload: bytes) -> None:
        if kind != P.DATA_PACKAGE or not payload or not 1 <= payload[0] <= len(conn.inputs):
            return
        names, _, st = conn.inputs[payload[0] - 1]
        values = dict(zip(names, st.unpack(payload[1 : 1 + st.size])))
        o = self.reg_offset
        cmd = values.get(f"input_int_register_{o}")
        qd = [values.get(f"input_double_register_{o + i}", 0.0) for i in range(6)] if cmd == CMD_SPEEDJ else None
        self.frozen_inputs += 1
        self.log("input_while_frozen", cmd=cmd, qd=qd)

    def _rtde_message(self, conn: _RtdeConn, kind: int, payload: bytes) -> None:
        if kind == P.REQUEST_PROTOCOL_VERSION:
            conn.send(P.message(kind, b"\x01"))
        elif kind == P.GET_URCONTROL_VERSION:
            conn.send(P.message(kind, struct.pack(">IIII", *VERSION)))
        elif kind == P.SETUP_OUTPUTS:
            names = [n for n in payload[8:].decode().strip("\x00").split(",") if n]
            types = [P.rtde_type(n) for n in names]
            if "NOT_FOUND" not in types:
                conn.outputs.append((names, types, P.recipe_struct(types)))
            self.log("setup_outputs", conn=conn.index, count=len(names),
                     not_found=[n for n, t in zip(names, types) if t == "NOT_FOUND"])  # fmt: skip
            tail = "," if payload.rstrip(b"\x00").endswith(b",") else ""
            conn.send(P.message(kind, bytes([len(conn.outputs)]) + (",".join(types) + tail).encode()))
        elif kind == P.SETUP_INPUTS:
            names = [n for n in payload.decode().strip("\x00").split(",") if n]
            # as on a real controller: an input another open connection has in a recipe is IN_USE (recipe id 0)
            held = {n for c in list(self.conns) if c is not conn and not c.closed for ns, _, _ in c.inputs for n in ns}
            types = ["IN_USE" if n in held else P.rtde_type(n) for n in names]
            tail = "," if payload.rstrip(b"\x00").endswith(b",") else ""
            if "IN_USE" in types:
                self.log("setup_inputs_in_use", conn=conn.index, names=[n for n in names if n in held])
                conn.send(P.message(kind, bytes([0]) + (",".join(types) + tail).encode()))
                return
            conn.inputs.append((names, types, P.recipe_struct([t if t != "NOT_FOUND" else "DOUBLE" for t in types])))
            conn.send(P.message(kind, bytes([len(conn.inputs)]) + (",".join(types) + tail).encode()))
        elif kind == P.START:
            conn.streaming = True
            conn.send(P.message(kind, b"\x01"))
            self.log("rtde_start", conn=conn.index, inputs=len(conn.inputs))
        elif kind == P.PAUSE:
            conn.streaming = False
            conn.send(P.message(kind, b"\x01"))
            self.log("rtde_pause", conn=conn.index)
        elif kind == P.DATA_PACKAGE:
            self._input_package(conn, payload)

    def _input_package(self, conn: _RtdeConn, payload: bytes) -> None:
        rid = payload[0]
        if not 1 <= rid <= len(conn.inputs):
            return
        names, _, st = conn.inputs[rid - 1]
        values = st.unpack(payload[1 : 1 + st.size])
        with self._lock:
            for name, value in zip(names, values):
                if name.startswith("input_int_register_"):
                    self.in_int[int(name[19:])] = value
                elif name.startswith("input_double_register_"):
                    self.in_double[int(name[22:])] = value
            self.last_input_t = time.monotonic()
            self.ticks_since_input = 0
            cmd = self.in_int[self.reg_offset]
            self.commands[cmd] = self.commands.get(cmd, 0) + 1
            if self.commands[cmd] == 1 and cmd != 0:
                self.log("command_first_seen", cmd=cmd, name=COMMAND_NAMES.get(cmd, "other"), recipe=rid)
            if cmd == CMD_SPEEDJ:
                o = self.reg_offset
                qd = self.in_double[o : o + 6]
                now = self.log_time()
                self.speedj_count += 1
                self.speedj_first = now if self.speedj_first is None else self.speedj_first
                self.speedj_last = now
                self.speedj_max_abs = max(self.speedj_max_abs, max(abs(x) for x in qd))
                self.speedj_max_accel = max(self.speedj_max_accel, self.in_double[o + 6])

    def log_time(self) -> float:
        return time.monotonic() - self.log.t0

    # ------------------------------------------------------------------ dashboard and script port
    def _dashboard(self, sock: socket.socket) -> None:
        if self.frozen:
            return self._wait_frozen(sock)
        self.other_socks.append(sock)
        try:
            sock.sendall(b"Connected: Universal Robots Dashboard Server\n")
            buf = b""
            while not self._stop.is_set():
                chunk = sock.recv(4096)
                if not chunk:
                    break
                buf += chunk
                while b"\n" in buf:
                    line, buf = buf.split(b"\n", 1)
                    reply = self._dashboard_reply(line.decode(errors="replace").strip())
                    sock.sendall(reply.encode() + b"\n")
        except OSError:
            pass
        with contextlib.suppress(OSError):
            sock.close()

    def _dashboard_reply(self, command: str) -> str:
        self.log("dashboard", command=command)
        c = command.lower()
        with self._lock:
            if c == "polyscopeversion":
                return POLYSCOPE
            if c == "get serial number":
                return SERIAL
            if c == "is in remote control":
                return "true"
            if c == "stop":
                self._end_program("dashboard stop")
                return "Stopped"
            if c == "play":
                if self.script:
                    self._start_program()
                    return "Starting program"
                return "Failed to execute: play"
            if c == "robotmode":
                return "Robotmode: RUNNING"
            if c == "safetystatus" or c == "safetymode":
                return (
                    "Safetystatus: "
                    + {1: "NORMAL", 2: "REDUCED", 3: "PROTECTIVE_STOP", 5: "SAFEGUARD_STOP", 7: "ROBOT_EMERGENCY_STOP"}[
                        self.safety_mode
                    ]
                )
            if c == "programstate":
                return ("PLAYING" if self.runtime_state == RUNTIME_PLAYING else "STOPPED") + " rtde_control"
            if c == "running":
                return f"Program running: {str(self.runtime_state == RUNTIME_PLAYING).lower()}"
            if c == "quit":
                return "Disconnected"
            if c in ("power on", "brake release", "unlock protective stop", "close safety popup", "close popup"):
                return {"power on": "Powering on", "brake release": "Brake releasing",
                        "unlock protective stop": "Protective stop releasing"}.get(c, "closing popup")  # fmt: skip
        return f"could not understand: '{command}'"

    def _script(self, sock: socket.socket) -> None:
        if self.frozen:
            return self._wait_frozen(sock)
        self.other_socks.append(sock)
        buf = ""
        try:
            while not self._stop.is_set():
                chunk = sock.recv(65536)
                if not chunk:
                    break
                buf += chunk.decode(errors="replace")
                if re.search(r"^def \w+\(\):", buf, re.M) and re.search(r"^end\s*$", buf, re.M):
                    self._load_script(buf)
                    buf = ""
        except OSError:
            pass
        with contextlib.suppress(OSError):
            sock.close()

    def _load_script(self, text: str) -> None:
        m = re.search(r"reg_offset_int\s*=\s*(?:#[^\n]*\n)?\s*(\d+)", text)
        with self._lock:
            self.reg_offset = int(m.group(1)) if m else 0
            self.script = text
            self.log("script_received", chars=len(text), reg_offset=self.reg_offset)
            self._start_program()

    # ------------------------------------------------------------------ the control script's main loop
    def _start_program(self) -> None:
        o = self.reg_offset
        self.runtime_state = RUNTIME_PLAYING
        self.robot_status_bits |= 2
        self.out_int[o + 2] = 0
        self.out_int[o] = 1
        self.executing = False
        self.pending = None
        self.v_cmd = [0.0] * 6
        self.watchdog_hz = 0.0  # a new program has no watchdog until it sets one, as on a real controller
        if self.program_t0 is None:
            self.program_t0 = time.monotonic()
        self.log("program_start")

    def _end_program(self, why: str) -> None:
        if self.runtime_state == RUNTIME_PLAYING:
            self.log("program_end", why=why)
        self.runtime_state = RUNTIME_STOPPED
        self.robot_status_bits &= ~2
        self.v_cmd = [0.0] * 6
        self.pending = None

    def _script_cycle(self) -> None:
        o = self.reg_offset
        cmd = self.in_int[o]
        if cmd in RT_COMMANDS:
            if cmd == CMD_SPEEDJ:
                self.v_cmd = list(self.in_double[o : o + 6])
                self.accel = float(self.in_double[o + 6])
            self.out_int[o] = 1
        elif cmd == 0:
            self.executing = False
            self.out_int[o] = 1
        elif cmd == CMD_STOP_SCRIPT:
            self.log("stopScript")
            self._end_program("stopScript")
        elif not self.executing:
            self.executing = True
            if cmd in (CMD_SPEEDSTOP, CMD_STOPJ):
                self.v_cmd = [0.0] * 6
                self.accel = float(self.in_double[o]) or STOP_DECEL
                self.pending = "stop"
                self.out_int[o] = 0
                self.log("speedStop" if cmd == CMD_SPEEDSTOP else "stopJ", deceleration=self.accel)
            else:
                self._other_command(cmd)
                self.out_int[o] = 2
        if self.pending == "stop" and max(abs(x) for x in self.physics.target_qd) < 1e-9:
            self.pending = None
            self.out_int[o] = 2

    def _other_command(self, cmd: int) -> None:
        o = self.reg_offset
        if cmd == CMD_SET_WATCHDOG:
            self.watchdog_hz = float(self.in_double[o])
            self.ticks_since_input = 0
            self.log("watchdog", min_frequency=self.watchdog_hz)
        else:
            self.log("command", cmd=cmd, double0=self.in_double[o])

    def _fault_clock(self) -> float | None:
        return None if self.program_t0 is None else time.monotonic() - self.program_t0

    def _apply_faults(self) -> None:
        t = self._fault_clock()
        while self.faults and t is not None and self.faults[0].at_s <= t:
            f = self.faults.pop(0)
            self.log("fault", kind=f.kind, at_s=f.at_s)
            if f.kind == "protective_stop":
                self.safety_status_bits = BIT_PROTECTIVE
                self.safety_mode = SAFETY_PROTECTIVE
            elif f.kind == "emergency_stop":
                self.safety_status_bits = BIT_ROBOT_ESTOP | BIT_ESTOP
                self.safety_mode = SAFETY_ROBOT_ESTOP
                self._end_program("emergency stop")
            elif f.kind == "safeguard_stop":
                self.safety_status_bits = BIT_NORMAL | BIT_SAFEGUARD
                self.safety_mode = SAFETY_SAFEGUARD
            elif f.kind == "reduced":
                self.safety_status_bits = BIT_REDUCED
                self.safety_mode = SAFETY_REDUCED
            elif f.kind == "speed_scaling":
                self.speed_scaling = self.fault_speed_scaling
            elif f.kind == "pause":
                if self.runtime_state == RUNTIME_PLAYING:
                    self.runtime_state = RUNTIME_PAUSED
                    self.log("program_paused")
            elif f.kind == "drop":
                self._drop_all(end_program=False)
            elif f.kind == "freeze":
                self.frozen = True
            elif f.kind == "latency":
                self.latency = True

    def _drop_all(self, end_program: bool = True) -> None:
        with self._lock:
            conns, self.conns = self.conns, []
            others, self.other_socks = self.other_socks, []
        for c in conns:
            if not c.closed:
                c.close()
                self.log("rtde_disconnect", conn=c.index)
        for s in others:
            with contextlib.suppress(OSError):
                s.shutdown(socket.SHUT_RDWR)
                s.close()
        if end_program:
            self._end_program("connection dropped")

    # ------------------------------------------------------------------ state stream
    def _value(self, name: str) -> Any:
        ph = self.physics
        if name == "timestamp":
            return self.time_s
        if name in ("actual_q",):
            return ph.q
        if name == "actual_qd":
            return ph.qd
        if name in ("actual_current", "target_current"):
            return ph.current
        if name == "target_q":
            return ph.target_q
        if name == "target_qd":
            return ph.target_qd
        if name in ("target_moment", "actual_current_as_torque"):
            return ph.motor_torque
        if name == "runtime_state":
            return self.runtime_state
        if name == "robot_status_bits":
            return self.robot_status_bits
        if name == "safety_status_bits":
            return self.safety_status_bits
        if name in ("safety_mode", "safety_status"):
            return self.safety_mode
        if name == "robot_mode":
            return 7
        if name == "joint_mode":
            return [253] * 6
        if name in ("speed_scaling", "target_speed_fraction"):
            return self.speed_scaling
        if name == "joint_temperatures":
            return [30.0] * 6
        if name.startswith("output_int_register_"):
            return self.out_int[int(name[20:])]
        if name.startswith("output_double_register_"):
            return self.out_double[int(name[23:])]
        return None

    def _pack(self, conn: _RtdeConn) -> bytes:
        names, types, st = conn.outputs[-1]
        values: list[Any] = []
        for name, kind in zip(names, types):
            v = self._value(name)
            width = P.TYPE_WIDTH.get(kind)
            if width:
                values.extend(v if v is not None else [0.0 if kind.endswith("D") else 0] * width)
            elif v is None:
                values.append(False if kind == "BOOL" else (0.0 if kind == "DOUBLE" else 0))
            else:
                values.append(v)
        return P.message(P.DATA_PACKAGE, bytes([len(conn.outputs)]) + st.pack(*values))

    def _stream(self) -> None:
        packets = []
        with self._lock:
            conns = [c for c in self.conns if c.streaming and c.outputs and not c.closed]
            for c in conns:
                packets.append((c, self._pack(c)))
        if self.latency:
            self._delayed.append(packets)
            if len(self._delayed) <= self.latency_cycles:
                return
            packets = self._delayed.popleft()
        for c, data in packets:
            try:
                c.send(data)
            except OSError:
                c.close()

    # ------------------------------------------------------------------ main loop
    def run(self) -> None:
        t0 = time.monotonic()
        deadline = t0 + self.duration_s
        next_t = t0
        cycles = 0
        try:
            while not self._stop.is_set():
                now = time.monotonic()
                if now >= deadline:
                    self.log("duration_reached", duration_s=self.duration_s)
                    break
                with self._lock:
                    self._drain_inputs()
                    self._apply_faults()
                    self.ticks_since_input += 1
                    if self.watchdog_hz > 0 and self.runtime_state in (RUNTIME_PLAYING, RUNTIME_PAUSED):
                        # counted in controller cycles, so a stall of this process is not taken for silence
                        if self.ticks_since_input * PERIOD_S > 1.0 / self.watchdog_hz:
                            self.log("watchdog_expired", min_frequency=self.watchdog_hz)
                            self._end_program("watchdog")
                    if self.runtime_state == RUNTIME_PLAYING and not self.frozen:
                        self._script_cycle()
                    # frozen, the program keeps executing its last speedj (the watchdog ends it)
                    stopped = (
                        self.safety_mode not in (SAFETY_NORMAL, SAFETY_REDUCED) or self.runtime_state != RUNTIME_PLAYING
                    )
                    if stopped:
                        self.physics.brake(STOP_DECEL)
                    else:
                        self.physics.tick([v * self.speed_scaling for v in self.v_cmd], self.accel)
                    self.time_s += PERIOD_S
                    contact = bool(getattr(self.physics, "in_contact", False))
                    if contact != self.in_contact:
                        self.in_contact = contact
                        self.contacts += contact
                        self.log("contact_start" if contact else "contact_end", q=list(self.physics.q))
                if not self.frozen:
                    self._stream()
                cycles += 1
                next_t += PERIOD_S
                delay = next_t - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                elif delay < -PERIOD_S:
                    next_t = time.monotonic()  # late (a loaded machine): skip the lost slots, never burst
        finally:
            self.stop()
            self.log("summary", cycles=cycles, **self.summary())
            self.close()

    def summary(self) -> dict:
        span = (self.speedj_last - self.speedj_first) if self.speedj_count > 1 else 0.0
        return {
            "speedj_count": self.speedj_count,
            "speedj_rate_hz": (self.speedj_count - 1) / span if span > 0 else 0.0,
            "speedj_max_abs_qd": self.speedj_max_abs,
            "speedj_max_acceleration": self.speedj_max_accel,
            "commands": {str(k): v for k, v in sorted(self.commands.items())},
            "final_q": list(self.physics.q),
            "contacts": self.contacts,
            "inputs_while_frozen": self.frozen_inputs,
        }

    def stop(self) -> None:
        self._stop.set()

    def close(self) -> None:
        self._stop.set()
        for s in self._listeners:
            with contextlib.suppress(OSError):
                s.close()
        self._drop_all() if self.conns or self.other_socks else None
        self.log.close()
