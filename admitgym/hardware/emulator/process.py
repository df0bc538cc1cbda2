"""Start ``admitgym emulate`` as its own process (ur_rtde's constructors hold the GIL while they block)."""

from __future__ import annotations

import atexit
import os
import select
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence

from admitgym.hardware.emulator.events import read_events


class EmulatorProcess:
    """``with EmulatorProcess("127.0.0.7", physics="kinematic") as emu: ...``; ``emu.events()`` reads its log."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        physics: str = "kinematic",
        scenario: str = "none",
        settings: Sequence[str] = (),
        faults: Sequence[str] = (),
        duration_s: float = 30.0,
        ready_timeout_s: float = 20.0,
        events_path: str | None = None,
    ) -> None:
        self.host = host
        if events_path is None:  # a temporary event log, removed when this process exits
            fd, events_path = tempfile.mkstemp(prefix="admitgym-emu-", suffix=".jsonl")
            os.close(fd)
            atexit.register(_remove, events_path)
        self.events_path = events_path
        self.argv = [sys.executable, "-m", "admitgym", "emulate", "--host", host, "--physics", physics,
                     "--scenario", scenario, "--duration", str(duration_s), "--events", self.events_path]  # fmt: skip
        for s in settings:
            self.argv += ["--set", s]
        for f in faults:
            self.argv += ["--fault", f]
        self.ready_timeout_s = ready_timeout_s
        self.proc: subprocess.Popen | None = None
        self.ready_line = ""

    def start(self) -> EmulatorProcess:
        self.proc = subprocess.Popen(self.argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + self.ready_timeout_s
        while time.monotonic() < deadline:
            r, _, _ = select.select([self.proc.stdout], [], [], 0.1)
            if r:
                line = self.proc.stdout.readline()
                if line.startswith("READY"):
                    self.ready_line = line.strip()
                    return self
                if not line and self.proc.poll() is not None:
                    break
        err = self.proc.stderr.read() if self.proc.poll() is not None else ""
        self.stop()
        raise RuntimeError(f"emulator did not become ready on {self.host}: {err.strip()}")

    def stop(self, timeout_s: float = 5.0) -> int | None:
        if self.proc is None:
            return None
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout_s)
        return self.proc.returncode

    def events(self, kind: str | None = None) -> list[dict]:
        if not os.path.exists(self.events_path):
            return []
        ev = read_events(self.events_path)
        return [e for e in ev if kind is None or e["event"] == kind]

    def __enter__(self) -> EmulatorProcess:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()


def _remove(path: str) -> None:
    try:
        os.unlink(path)
    except FileNotFoundError:
        pass
