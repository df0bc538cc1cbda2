"""`admitgym tune` end to end: random search and CMA-ES on 8 episodes each, the comparison and its plots."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
PNG = b"\x89PNG\r\n\x1a\n"


def admitgym(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "admitgym", *args], capture_output=True, text=True, timeout=300, cwd=ROOT
    )


@pytest.fixture
def tiny_config(tmp_path):
    path = tmp_path / "tiny.yaml"
    cfg = {
        "n_envs": 1,
        "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
        "cmaes": {"popsize": 4},
    }
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_tune_random_and_cmaes_writes_the_comparison(tmp_path, tiny_config):
    out = tmp_path / "cmp"
    r = admitgym(
        "tune", "--method", "random,cmaes", "--episodes", "8", "--config", str(tiny_config), "--out", str(out),
        "--seed", "5", "--no-progress",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    for m in ("random", "cmaes"):
        with (out / m / "history.csv").open() as fh:
            assert len(list(csv.DictReader(fh))) == 8
        run = json.loads((out / m / "run.json").read_text())
        assert run["seed"] == 5 and run["episodes"] == 8 and run["method"] == m
        assert json.loads((out / m / "best.json").read_text())["method"] == m
    text = (out / "comparison.md").read_text()
    assert "| random | 8 |" in text and "| cmaes | 8 |" in text and "Table 1" in text and "cN" in text
    assert "Winner:" in text
    assert (out / "reward_vs_episodes.png").read_bytes()[:8] == PNG
    assert (out / "front.png").read_bytes()[:8] == PNG
    assert "winner:" in r.stdout


def test_tune_rejects_an_unknown_method_and_a_bad_key(tmp_path, tiny_config):
    r = admitgym("tune", "--method", "random,grid", "--config", str(tiny_config), "--out", str(tmp_path))
    assert r.returncode == 2 and "grid" in r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("cmaes: {sigma: 0.3}\n")
    r = admitgym("tune", "--method", "cmaes", "--config", str(bad), "--out", str(tmp_path))
    assert r.returncode == 2 and "cmaes.sigma" in r.stderr
