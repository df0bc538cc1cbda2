"""A profile for the user's own arm: `tune --calibration` -> `export` -> `evaluate`, on the calibrated twin.

The calibration file is the one `admitgym identify` writes (its own writer, calibration_yaml): dead time 9.3 ms,
which the twin's 0.5 ms delay line rounds to 9.5 ms, PD frequency 18.5 Hz, A* 4 rad/s^2.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from admitgym import profile as prof

ROOT = Path(__file__).resolve().parents[1]
SERVO = {"dead_time": 0.0095, "bandwidth_hz": 18.5, "accel_limit": 4.0}  # as applied: 9.3 ms -> 19 x 0.5 ms


def admitgym(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "admitgym", *args], capture_output=True, text=True, timeout=300, cwd=cwd
    )


def write_calibration(path: Path, dead_time: float = 0.0093, bandwidth_hz: float = 18.5) -> Path:
    from admitgym.hardware.identify import calibration_yaml

    result = {"dead_time": dead_time, "bandwidth_hz": bandwidth_hz, "accel": 4.0, "dead_time_cycles": 4.65,
              "dead_time_edges": [dead_time] * 4, "bandwidth_fit_rms": 0.001, "samples": 2000}  # fmt: skip
    path.write_text(calibration_yaml(result, 0, "127.0.0.1"))
    return path


def tiny_config(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.yaml"
    cfg = {
        "n_envs": 1,
        "env": {"scenarios": ["contact"], "episode_overrides": {"contact": {"duration": 1.8}}},
        "selection": {"top": 1, "contexts": 1},
    }
    path.write_text(yaml.safe_dump(cfg))
    return path


def tune(tmp_path: Path, cal: Path) -> Path:
    run = tmp_path / "run"
    r = admitgym("tune", "--method", "random", "--episodes", "4", "--config", str(tiny_config(tmp_path)),
                 "--calibration", str(cal), "--out", str(run), "--seed", "3", "--no-progress")  # fmt: skip
    assert r.returncode == 0, r.stderr
    return run


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_tune_with_a_calibration_exports_a_profile_for_that_arm_judged_on_its_twin(tmp_path):
    cal = write_calibration(tmp_path / "calib.yaml")
    run = tune(tmp_path, cal)
    meta = json.loads((run / "run.json").read_text())
    assert meta["calibration"] == {"path": str(cal.resolve()), "sha256": sha(cal), "servo": SERVO}
    with (run / "history.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert rows and all(float(r["dead_time"]) == 0.0095 and float(r["bandwidth_hz"]) == 18.5 for r in rows)

    out, ev = tmp_path / "mine.yaml", tmp_path / "ev.json"
    r = admitgym("export", "--run", str(run), "--out", str(out), "--episodes", "2", "--seeds", "1",
                 "--evaluation-json", str(ev))  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert f"evaluating on the twin calibrated by {cal.resolve()}: dead time 9.50 ms, PD frequency 18.5 Hz" in r.stdout
    p = prof.load(out)
    assert p.provenance["calibration"] == {"path": str(cal.resolve()), "sha256": sha(cal), "servo": SERVO}
    assert p.provenance["context"]["dead_time"] == 0.0095 and p.provenance["context"]["bandwidth_hz"] == 18.5
    applied = {"servo.dead_time": 0.0095, "servo.bandwidth_hz": 18.5, "servo.accel_limit": 4.0}
    assert p.evaluation["settings"]["overrides"] == applied
    assert json.loads(ev.read_text())["settings"]["calibration"]["sha256"] == sha(cal)

    # evaluate --profile: the provenance's calibration, said so, with no --calibration given
    r = admitgym("evaluate", "--profile", str(out), "--scenario", "contact", "--contexts", "default",
                 "--set", "duration=1.0", "--json", "-")  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert f"calibrated twin: {cal.resolve()} (named by the profile's provenance" in r.stderr
    settings = json.loads(r.stdout)["settings"]
    assert {k: settings["overrides"][k] for k in applied} == applied
    assert settings["calibration"] == str(cal.resolve())
    r = admitgym("evaluate", "--profile", str(out), "--scenario", "contact", "--contexts", "default",
                 "--set", "duration=1.0", "--json", "-", "--no-calibration")  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "servo.dead_time" not in json.loads(r.stdout)["settings"]["overrides"]


def test_a_changed_or_missing_calibration_stops_evaluate_and_export_naming_it(tmp_path):
    cal = write_calibration(tmp_path / "calib.yaml")
    run = tune(tmp_path, cal)
    out = tmp_path / "mine.yaml"
    assert admitgym("export", "--run", str(run), "--out", str(out), "--no-evaluate").returncode == 0
    assert prof.load(out).provenance["calibration"]["sha256"] == sha(cal)
    old = sha(cal)
    write_calibration(cal, dead_time=0.012)  # the file changes after tuning
    quick = ["--scenario", "contact", "--contexts", "default", "--set", "duration=1.0"]
    r = admitgym("evaluate", "--profile", str(out), *quick)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert f"its calibration file {cal.resolve()} has changed (sha256 {sha(cal)[:12]}..., recorded {old[:12]}" in (
        r.stderr
    )
    r = admitgym("export", "--run", str(run), "--out", str(tmp_path / "again.yaml"), "--no-evaluate")
    assert r.returncode == 2 and f"--run {run}: its calibration file {cal.resolve()} has changed" in r.stderr
    assert not (tmp_path / "again.yaml").exists()
    # given explicitly, the changed file is used, with a warning
    r = admitgym("evaluate", "--profile", str(out), *quick, "--calibration", str(cal), "--json", "-")
    assert r.returncode == 0, r.stderr
    assert f"warning: {out} was tuned for the calibration {cal.resolve()}" in r.stderr
    assert json.loads(r.stdout)["settings"]["overrides"]["servo.dead_time"] == 0.012
    cal.unlink()
    r = admitgym("evaluate", "--profile", str(out), *quick)
    assert r.returncode == 2 and f"{out}: its calibration file {cal.resolve()} is missing" in r.stderr
    assert "--calibration PATH" in r.stderr


def _export_args(run: Path, out: Path, *extra: str) -> argparse.Namespace:
    from admitgym.cli import export

    p = argparse.ArgumentParser()
    export.configure(p)
    return p.parse_args(["--run", str(run), "--out", str(out), "--episodes", "2", "--seeds", "1", *extra])


def _planned_servo(monkeypatch, args) -> list[tuple[float, float, float]]:
    """(dead time, PD frequency, A*) of the scenario each episode of export's evaluation ran."""
    import admitgym.evaluation.episodes as evaluation
    from admitgym.cli import export
    from admitgym.sim.scenario import load_scenario
    from admitgym.sim.servo import pd_frequency

    plans = []
    original = evaluation.evaluate

    def spy(params, plan, **kw):
        plans.append(plan)
        return original(params, plan, **kw)

    monkeypatch.setattr(evaluation, "evaluate", spy)
    assert export.run(args) == 0
    (plan,) = plans
    out = []
    for ep in plan:
        servo = load_scenario(ep.scenario, ep.overrides_dict()).config["servo"]
        out.append((servo["dead_time"], pd_frequency(servo), servo["accel_limit"]))
    return out


def _hand_run(tmp_path: Path, env: dict) -> Path:
    from admitgym.control import LimiterParams

    run = tmp_path / "run"
    run.mkdir()
    (run / "best.json").write_text(json.dumps({"params": LimiterParams.paper().to_dict(), "method": "cmaes"}))
    cfg = {"env": {"scenarios": ["contact"], **env}}
    (run / "run.json").write_text(json.dumps({"method": "cmaes", "config": cfg, "seed": 0}))
    return run


def test_export_evaluates_on_the_calibrated_twin_and_otherwise_on_the_held_out_grid(tmp_path, monkeypatch):
    cal = write_calibration(tmp_path / "calib.yaml")
    # a run whose run.json predates the calibration record: its config's env.calibration still counts
    run = _hand_run(tmp_path, {"calibration": str(cal)})
    servo = _planned_servo(monkeypatch, _export_args(run, tmp_path / "p.yaml"))
    assert servo == [(0.0095, 18.5, 4.0)] * 2
    assert prof.load(tmp_path / "p.yaml").provenance["calibration"]["servo"] == SERVO
    # no calibration: the held-out grid's own dead times and PD frequencies, the scenario's A*
    other = tmp_path / "generic"
    other.mkdir()
    servo = _planned_servo(monkeypatch, _export_args(_hand_run(other, {}), other / "p.yaml"))
    assert all(d in (0.0045, 0.0055, 0.0065, 0.0075) and f in (17.5, 22.0, 27.0, 35.0) for d, f, _ in servo)
    assert prof.load(other / "p.yaml").provenance["calibration"] is None


def test_export_calibration_flag_overrides_the_runs_with_a_warning(tmp_path, monkeypatch, capsys):
    cal = write_calibration(tmp_path / "calib.yaml")
    mine = write_calibration(tmp_path / "arm2.yaml", dead_time=0.0071, bandwidth_hz=30.0)
    run = _hand_run(tmp_path, {"calibration": str(cal)})
    servo = _planned_servo(monkeypatch, _export_args(run, tmp_path / "p.yaml", "--calibration", str(mine)))
    assert servo == [(0.007, 30.0, 4.0)] * 2  # 7.1 ms -> 14 x 0.5 ms
    assert f"warning: {run} was tuned on the calibration {cal}; --calibration {mine} differs" in capsys.readouterr().err
    rec = prof.load(tmp_path / "p.yaml").provenance["calibration"]
    assert rec["path"] == str(mine.resolve()) and rec["sha256"] == sha(mine) and rec["servo"]["dead_time"] == 0.007


@pytest.mark.parametrize("bad", ["not-a-mapping", {"sha256": "00"}])
def test_a_malformed_provenance_calibration_is_named(tmp_path, bad):
    p = prof.load(ROOT / "configs/profiles/paper-table1.yaml")
    path = tmp_path / "p.yaml"
    prof.save(prof.Profile(**{**p.__dict__, "provenance": {**p.provenance, "calibration": bad}}), path)
    r = admitgym("evaluate", "--profile", str(path), "--scenario", "contact", "--contexts", "default")
    assert r.returncode == 2 and "calibration" in r.stderr and "Traceback" not in r.stderr
