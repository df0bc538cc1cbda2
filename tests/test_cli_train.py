"""`admitgym train` end to end in a subprocess: two parallel environments, checkpoints, --resume."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


def admitgym(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "admitgym", *args], capture_output=True, text=True, timeout=300, cwd=ROOT
    )


def _config(tmp_path: Path, episodes: int, **extra) -> Path:
    cfg = {
        "seed": 2,
        "episodes": episodes,
        "n_envs": 2,
        "checkpoint_every": 16,
        "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
        "ppo": {"n_steps": 8, "batch_size": 16, "n_epochs": 2},
        **extra,
    }
    path = tmp_path / f"tiny{episodes}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_train_with_two_envs_then_resume_to_a_larger_budget(tmp_path):
    out = tmp_path / "run"
    r = admitgym("train", "--config", str(_config(tmp_path, 32)), "--out", str(out), "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "J=" in r.stdout and str(out) in r.stdout
    for name in ("run.json", "history.csv", "best.json", "model.zip"):
        assert (out / name).exists(), name
    best = json.loads((out / "best.json").read_text())
    assert best["budget"]["total"] <= 32  # every rollout counted: episodes, Table 1 references, selection
    n = best["num_timesteps"]
    r = admitgym("train", "--config", str(_config(tmp_path, 96)), "--out", str(out), "--resume", "--no-progress")
    assert r.returncode == 0, r.stderr
    best = json.loads((out / "best.json").read_text())
    m = best["num_timesteps"]
    assert m > n and best["budget"]["total"] <= 96
    with (out / "history.csv").open() as fh:
        assert [int(x["episode"]) for x in csv.DictReader(fh)] == list(range(1, m + 1))


def test_a_bad_config_key_exits_2_naming_it(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("episodes: 10\nppo: {n_stepz: 4}\n")
    r = admitgym("train", "--config", str(path))
    assert r.returncode == 2
    assert "ppo.n_stepz" in r.stderr and "Traceback" not in r.stderr
    r = admitgym("train", "--config", str(tmp_path / "missing.yaml"))
    assert r.returncode == 2 and "missing.yaml" in r.stderr


@pytest.mark.slow
@pytest.mark.parametrize("target", ["process", "group"])  # kill -INT PID, or Ctrl-C at a terminal
def test_a_real_interruption_loses_at_most_one_checkpoint_interval(tmp_path, target):
    out = tmp_path / "run"
    cfg = _config(tmp_path, 400)
    cmd = [sys.executable, "-m", "admitgym", "train", "--config", str(cfg), "--out", str(out), "--no-progress"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
    deadline = time.monotonic() + 240
    while not (out / "checkpoints" / "model_32_steps.zip").exists():
        assert proc.poll() is None and time.monotonic() < deadline, "training ended before its first checkpoints"
        time.sleep(0.2)
    if target == "group":
        os.killpg(proc.pid, signal.SIGINT)  # the workers of the SubprocVecEnv get it too
    else:
        proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=60)
    assert proc.returncode != 0 and not (out / "model.zip").exists()
    with (out / "history.csv").open() as fh:
        done = len(list(csv.DictReader(fh)))
    steps = max(int(p.name.split("_")[1]) for p in (out / "checkpoints").glob("model_*_steps.zip"))
    assert done - steps <= 16 + 2  # at most one interval (plus one vector step) past the newest checkpoint
    total = 3 * done + 96  # the count resumes with every episode simulated so far, lost ones included
    r = admitgym("train", "--config", str(_config(tmp_path, total)), "--out", str(out), "--resume", "--no-progress")
    assert r.returncode == 0, r.stderr
    m = json.loads((out / "model.json").read_text())["num_timesteps"]
    assert m > steps
    with (out / "history.csv").open() as fh:
        assert [int(x["episode"]) for x in csv.DictReader(fh)] == list(range(1, m + 1))
