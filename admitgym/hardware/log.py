"""The runner's log: a CSV row per cycle, flushed as written, so a crash keeps every cycle so far."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TextIO


def header(joints: Sequence[int]) -> list[str]:
    """Column names: time, robot time, q and currents of all six joints, then f, p_d, q_k, v_k, a_k, j_k and
    the commanded v per controlled joint, the index of its active parameter set (``set``: 0 without a schedule;
    a profile's schedule.sets[i]), the runner's work time (us), the overrun flag, the stale-sample flag (zero
    velocity commanded) and the robot's safety status bits. Rows of the force zeroing at start have cycle -1."""
    cols = ["cycle", "time_s", "robot_time_s"]
    cols += [f"q{i}" for i in range(6)] + [f"current{i}" for i in range(6)]
    for name in ("f", "pd", "q_k", "v_k", "a_k", "j_k", "v_cmd", "set"):
        cols += [f"{name}{j}" for j in joints]
    return [*cols, "work_us", "overrun", "stale", "safety_bits"]


class CycleLog:
    """Writes rows of floats to ``path`` (CSV); ``None`` writes nothing."""

    def __init__(self, path: str | None, joints: Sequence[int]) -> None:
        self._fh: TextIO | None = open(path, "w", encoding="utf-8", buffering=1 << 16) if path else None
        self.rows = 0
        if self._fh:
            self._fh.write(",".join(header(joints)) + "\n")
            self._fh.flush()

    def write(self, row: Sequence[float]) -> None:
        if self._fh is None:
            return
        self._fh.write(",".join(map(repr, row)) + "\n")
        self._fh.flush()
        self.rows += 1

    def close(self) -> None:
        if self._fh is not None and not self._fh.closed:
            self._fh.flush()
            self._fh.close()
