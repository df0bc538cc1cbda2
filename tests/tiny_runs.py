"""Shared by the tuner tests: a training config small enough for a test (30 episodes of a 1.8 s contact), and
a CSV reader."""

from __future__ import annotations

import csv
from pathlib import Path

TINY = {
    "episodes": 30,
    "n_envs": 1,
    "checkpoint_every": 8,
    "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
    "cmaes": {"popsize": 4, "sigma0": 0.4, "repeats": 1},
    "selection": {"top": 2, "contexts": 2},
}


def csv_rows(path: Path) -> tuple[list[str] | None, list[dict[str, str]]]:
    """(header, rows) of a CSV file."""
    with Path(path).open(newline="") as fh:
        reader = csv.DictReader(fh)
        return reader.fieldnames, list(reader)
