"""The emulator's event log: one JSON object per line, flushed as written, so a test can read it at any time."""

from __future__ import annotations

import json
import threading
import time
from typing import Any


class EventLog:
    """Appends ``{"t": seconds since start, "event": name, ...}`` lines to a file (or nowhere when path is None)."""

    def __init__(self, path: str | None) -> None:
        self._file = open(path, "a", encoding="utf-8") if path else None
        self._lock = threading.Lock()
        self.t0 = time.monotonic()

    def __call__(self, event: str, **fields: Any) -> None:
        if self._file is None:
            return
        record = {"t": round(time.monotonic() - self.t0, 6), "event": event, **fields}
        line = json.dumps(record, default=float) + "\n"
        with self._lock:
            if not self._file.closed:
                self._file.write(line)
                self._file.flush()

    def close(self) -> None:
        with self._lock:
            if self._file is not None and not self._file.closed:
                self._file.close()


def read_events(path: str) -> list[dict]:
    """Every complete event of a log file (a line being written is skipped)."""
    out = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                continue
    return out
