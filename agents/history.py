"""A run's ``history.csv``: one row per simulated episode (:data:`HISTORY_COLUMNS`), written as the run goes,
read back, and truncated for a resume.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from admitgym.configio import write_atomic

HISTORY_COLUMNS = (
    "episode", "reward", "vibration_ratio", "responsiveness_ratio", "contact_losses", "violations",
    "J", "Js", "Jy", "H", "scenario", "dead_time", "bandwidth_hz", "stiffness_class", "pole_stiffness", "payload",
)  # fmt: skip


def history_row(episode: int, info: Mapping[str, Any]) -> dict[str, Any]:
    """The history row of one episode from the environment's step info."""
    ctx, par, met = info["context"], info["params"], info["metrics"]
    row = {
        "episode": int(episode),
        "reward": float(info["reward"]),
        "vibration_ratio": float(info["vibration_ratio"]),
        "responsiveness_ratio": float(info["responsiveness_ratio"]),
        "contact_losses": int(met["contact_losses"]),
        "violations": int(met["violations"]),
    }
    for k in ("J", "Js", "Jy", "H"):
        v = par[k]
        row[k] = float(v if np.isscalar(v) else np.asarray(v, dtype=float)[0])
    for k in ("scenario", "dead_time", "bandwidth_hz", "stiffness_class", "pole_stiffness", "payload"):
        row[k] = ctx[k]
    return row


class HistoryWriter:
    """Appends rows to ``history.csv``, flushing each so an interrupted run keeps its episodes."""

    def __init__(self, path: Path, append: bool = False) -> None:
        self.path = Path(path)
        exists = append and self.path.exists() and self.path.stat().st_size > 0
        self._fh = self.path.open("a" if exists else "w", newline="")
        self._w = csv.DictWriter(self._fh, fieldnames=HISTORY_COLUMNS)
        if not exists:
            self._w.writeheader()
        self.count = 0

    def write(self, row: Mapping[str, Any]) -> None:
        self._w.writerow({k: row[k] for k in HISTORY_COLUMNS})
        self._fh.flush()
        self.count += 1

    def close(self) -> None:
        self._fh.close()


def read_history(path: Path) -> list[dict[str, Any]]:
    """The rows of a history.csv, numbers converted."""
    rows = []
    with Path(path).open(newline="") as fh:
        for r in csv.DictReader(fh):
            out: dict[str, Any] = {}
            for k, v in r.items():
                if k in ("scenario", "stiffness_class"):
                    out[k] = v
                elif k in ("episode", "contact_losses", "violations"):
                    out[k] = int(v)
                else:
                    out[k] = float(v)
            rows.append(out)
    return rows


def truncate_history(path: Path, last_episode: int) -> int:
    """Keep only the rows with episode <= last_episode (for a resume); return how many remain."""
    path = Path(path)
    if not path.exists():
        return 0
    with path.open(newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if int(r["episode"]) <= last_episode]
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=HISTORY_COLUMNS)
    w.writeheader()
    w.writerows(rows)
    write_atomic(path, buf.getvalue())
    return len(rows)
