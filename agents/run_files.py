"""The files of a run directory: ``run.json`` (:class:`RunRecord`) and ``best.json`` (:func:`write_best`).

A run directory holds, for every method:

* ``run.json``: method, the full config, its sha256 ``config_hash`` (of the canonical JSON), seed, episodes,
  code version, start and finish times (UTC, ISO 8601) and the wall time in s; with ``env.calibration``, also
  ``calibration``: ``{path, sha256, servo}`` of that file (:func:`admitgym.sim.calibration.calibration_record`);
* ``history.csv``: one row per simulated episode (:data:`agents.history.HISTORY_COLUMNS`);
* ``best.json``: ``{"params": LimiterParams.to_dict(), "action": [4 floats], "reward": float, "method": str,
  ...}``, the best parameter set the method found.

RL runs also hold ``model.zip``, ``checkpoints/`` and ``tb/`` (TensorBoard).
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterable, Mapping
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import numpy as np

from admitgym.configio import config_hash
from admitgym.configio import write_json_atomic as write_json


def now_iso() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


class RunRecord:
    """Writes ``run.json`` at the start (finished = null) and again at the end with the wall time."""

    def __init__(self, out: Path, method: str, cfg: Mapping[str, Any], seed: int, episodes: int) -> None:
        self.out = Path(out)
        self.t0 = time.perf_counter()
        prev = {}
        if (self.out / "run.json").exists():
            try:
                prev = json.loads((self.out / "run.json").read_text())
            except (OSError, json.JSONDecodeError):
                prev = {}
        self.data = {
            "method": method,
            "config": dict(cfg),
            "config_hash": config_hash(cfg),
            "seed": int(seed),
            "episodes": int(episodes),
            "code_version": _code_version(),
            "started": now_iso(),
            "finished": None,
            "wall_s": None,
        }
        if cfg.get("env", {}).get("calibration"):
            from admitgym.sim.calibration import calibration_record

            # which file (and which bytes of it) the twin was calibrated with: export checks it is unchanged
            self.data["calibration"] = calibration_record(cfg["env"]["calibration"])
        self.prev_wall = float(prev.get("wall_s") or 0.0) if prev.get("method") == method else 0.0
        write_json(self.out / "run.json", self.data)

    def finish(self, resumed: bool = False) -> dict[str, Any]:
        self.data["finished"] = now_iso()
        self.data["wall_s"] = round(time.perf_counter() - self.t0 + (self.prev_wall if resumed else 0.0), 3)
        write_json(self.out / "run.json", self.data)
        return self.data


def _code_version() -> str:
    from admitgym._version import code_version

    return code_version()


def write_best(
    out: Path, method: str, action: Iterable[float], reward: float, base=None, space: str = "box", **extra: Any
) -> dict:
    """Write ``best.json`` for an action of the ``space`` map (Table 1's M, B, K, V, A, T stay fixed; the box
    keeps P too; 4 n numbers: one set per joint); return its content."""
    from admitgym.control.params import LimiterParams
    from admitgym.envs.space import action_map

    a = np.clip(np.asarray(list(action), dtype=float), -1.0, 1.0)
    params = action_map(space).to_params(a, base or LimiterParams.paper(), max(1, a.size // 4))
    best = {
        "params": params.to_dict(),
        "action": [float(x) for x in a],
        "action_space": space,
        "reward": float(reward),
        "method": method,
    }
    best.update(extra)
    write_json(Path(out) / "best.json", best)
    return best
