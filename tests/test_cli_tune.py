"""`admitgym tune` end to end: random search and CMA-ES on 24 episodes each, each in its own directory."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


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
        "cmaes": {"popsize": 4, "repeats": 1},
        "selection": {"top": 2, "contexts": 2},
    }
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_tune_random_and_cmaes_each_write_their_run(tmp_path, tiny_config):
    out = tmp_path / "two"
    r = admitgym(
        "tune", "--method", "random,cmaes", "--episodes", "24", "--config", str(tiny_config), "--out", str(out),
        "--seed", "5", "--no-progress",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    for m in ("random", "cmaes"):
        best = json.loads((out / m / "best.json").read_text())
        with (out / m / "history.csv").open() as fh:
            assert len(list(csv.DictReader(fh))) == best["budget"]["search"]
        assert best["budget"]["total"] <= 24
        run = json.loads((out / m / "run.json").read_text())
        assert run["seed"] == 5 and run["episodes"] == 24 and run["method"] == m
        assert best["method"] == m and best["action_space"] == "wide"
        assert f"{m}: best J=" in r.stdout
    assert not (out / "comparison.md").exists()  # comparing tuners is `admitgym compare`


def test_tune_rejects_an_unknown_method_and_a_bad_key(tmp_path, tiny_config):
    r = admitgym("tune", "--method", "random,grid", "--config", str(tiny_config), "--out", str(tmp_path))
    assert r.returncode == 2 and "grid" in r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("cmaes: {sigma: 0.3}\n")
    r = admitgym("tune", "--method", "cmaes", "--config", str(bad), "--out", str(tmp_path))
    assert r.returncode == 2 and "cmaes.sigma" in r.stderr
