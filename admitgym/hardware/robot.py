"""The thin ur_rtde wrapper: a connection probe with a deadline, the interfaces, reads, speedJ and the stop.

ur_rtde's constructors block forever, holding Python's GIL, on a peer that accepts the TCP connection and never
answers; no thread in this process could stop them. So :func:`probe` first checks with a plain socket and a
timeout that the RTDE port answers a protocol request (``>HBH`` = 5, ``V``, 2; the reply starts with a 3-byte
header), and a C-level timer (``faulthandler``) ends the process should a constructor still hang.
"""

from __future__ import annotations

import contextlib
import faulthandler
import socket
import struct
import sys
import time

from admitgym.errors import AdmitgymError

RTDE_PORT = 30004
SAFETY_PROTECTIVE_BIT = 1 << 2
SAFETY_ESTOP_BITS = (1 << 6) | (1 << 7)  # robot emergency stop, emergency stopped


class RobotError(AdmitgymError):
    """The robot cannot be reached or refused what the runner needs."""


def probe(host: str, timeout_s: float = 2.0, port: int = RTDE_PORT) -> float:
    """Check that ``host:port`` answers an RTDE protocol request within ``timeout_s``; the round trip in s."""
    t0 = time.monotonic()
    try:
        sock = socket.create_connection((host, port), timeout=timeout_s)
    except ConnectionRefusedError:
        raise RobotError(f"nothing listens on {host}:{port} (is the robot on and reachable?)") from None
    except TimeoutError:
        raise RobotError(f"{host}:{port} did not accept a connection within {timeout_s:g} s") from None
    except OSError as exc:
        raise RobotError(f"cannot connect to {host}:{port}: {exc.strerror or exc}") from None
    try:
        sock.settimeout(max(0.05, timeout_s - (time.monotonic() - t0)))
        sock.sendall(struct.pack(">HBH", 5, ord("V"), 2))
        head = b""
        while len(head) < 3:
            chunk = sock.recv(3 - len(head))
            if not chunk:
                raise RobotError(f"{host}:{port} closed the connection without answering the RTDE request")
            head += chunk
    except TimeoutError:
        raise RobotError(
            f"{host}:{port} accepted the connection but did not answer an RTDE request within {timeout_s:g} s"
        ) from None
    except OSError as exc:
        raise RobotError(f"{host}:{port}: {exc.strerror or exc} during the RTDE probe") from None
    finally:
        with contextlib.suppress(OSError):
            sock.close()
    if head[2] != ord("V"):
        raise RobotError(f"{host}:{port} answered the RTDE request with message type {head[2]}, not 'V'")
    return time.monotonic() - t0


class _Deadline:
    """A C-level timer that ends the process (exit 1) if a blocking ur_rtde call outlives ``seconds``."""

    def __init__(self, seconds: float, what: str) -> None:
        self.seconds, self.what = seconds, what

    def __enter__(self) -> _Deadline:
        sys.stderr.flush()
        faulthandler.dump_traceback_later(self.seconds, exit=True)
        return self

    def __exit__(self, *exc) -> None:
        faulthandler.cancel_dump_traceback_later()


class URRobot:
    """RTDEReceiveInterface and RTDEControlInterface for ``host``, constructed only after :func:`probe`."""

    def __init__(self, host: str, deadline_s: float = 5.0, probe_timeout_s: float = 2.0) -> None:
        self.host = host
        self.abandoned = False
        probe(host, probe_timeout_s)
        import rtde_control
        import rtde_receive

        with _Deadline(deadline_s, "connecting"):
            try:
                self.rcv = rtde_receive.RTDEReceiveInterface(host)
                self.ctl = rtde_control.RTDEControlInterface(host)
            except RuntimeError as exc:
                raise RobotError(f"ur_rtde could not connect to {host}: {str(exc).splitlines()[0]}") from None
        # bound getters, resolved once: the loop calls them every 2 ms
        self.actual_q = self.rcv.getActualQ
        self.actual_current = self.rcv.getActualCurrent
        self.timestamp = self.rcv.getTimestamp
        self.safety_bits = self.rcv.getSafetyStatusBits
        self.speed_j = self.ctl.speedJ
        self.init_period = self.ctl.initPeriod
        self.wait_period = self.ctl.waitPeriod
        self.target_qd = self.rcv.getTargetQd
        self.actual_qd = self.rcv.getActualQd

    def connected(self) -> bool:
        return bool(self.rcv.isConnected() and self.ctl.isConnected())

    def set_watchdog(self, min_frequency_hz: float) -> bool:
        return bool(self.ctl.setWatchdog(min_frequency_hz))

    def stop(self, deceleration: float = 10.0, stream_alive: bool = True, deadline_s: float = 5.0) -> dict:
        """speedStop, stopScript, disconnect; returns how long each took (s).

        With a dead state stream (lost or frozen) every one of these calls can block for seconds (ur_rtde waits
        for flags that no longer change), so none is made: ``abandoned`` is set and the caller ends the process
        with ``os._exit`` (the kernel closes the sockets; the controller's watchdog stops the arm).
        """
        times: dict[str, float] = {}
        if not stream_alive:
            self.abandoned = True
            return times
        with _Deadline(deadline_s, "stopping"):
            for name, call in (("speedStop", lambda: self.ctl.speedStop(deceleration)),
                               ("stopScript", self.ctl.stopScript), ("disconnect", self._disconnect)):  # fmt: skip
                t0 = time.monotonic()
                with contextlib.suppress(RuntimeError):
                    call()
                times[name] = time.monotonic() - t0
        return times

    def _disconnect(self) -> None:
        for iface in (self.ctl, self.rcv):
            with contextlib.suppress(RuntimeError):
                iface.disconnect()
