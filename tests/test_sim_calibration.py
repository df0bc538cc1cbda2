"""Calibration files of `admitgym identify` feed the twin's servo (reproduce, evaluate, train)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from admitgym.errors import ConfigError
from admitgym.hardware.identify import calibration_yaml
from admitgym.sim.calibration import calibration_overrides

ROOT = Path(__file__).resolve().parents[1]


def identified(tmp_path, dead_time=0.00613, bandwidth=21.5):
    result = {"dead_time": dead_time, "bandwidth_hz": bandwidth, "accel": 5.0, "dead_time_edges": [dead_time],
              "bandwidth_fit_rms": 0.001, "samples": 100}  # fmt: skip
    path = tmp_path / "cal.yaml"
    path.write_text(calibration_yaml(result, joint=0, robot="127.0.0.1"))
    return path


def test_identify_output_becomes_servo_overrides_with_the_dead_time_on_the_physics_grid(tmp_path):
    ov = calibration_overrides(identified(tmp_path))
    assert ov == {"servo.dead_time": 0.006, "servo.bandwidth_hz": 21.5, "servo.accel_limit": 5.0}
    assert calibration_overrides(None) == {}


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("kind: other\nschema_version: 1\nservo: {}\n", "kind"),
        ("kind: twin-calibration\nschema_version: 9\nservo: {}\n", "schema_version"),
        ("kind: twin-calibration\nschema_version: 1\n", "servo: missing"),
        ("kind: twin-calibration\nschema_version: 1\nservo: {dead_time: -1}\n", "servo.dead_time"),
        ("kind: twin-calibration\nschema_version: 1\nservo: {bandwidth_hz: fast}\n", "servo.bandwidth_hz"),
    ],
)
def test_bad_calibration_files_name_the_field(tmp_path, text, field):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=field):
        calibration_overrides(path)


def test_evaluate_uses_the_calibration_and_set_wins(tmp_path):
    cal = identified(tmp_path, dead_time=0.0101, bandwidth=20.0)
    r = subprocess.run(
        [sys.executable, "-m", "admitgym", "evaluate", "--profile", str(ROOT / "configs/profiles/paper-table1.yaml"),
         "--scenario", "contact", "--calibration", str(cal), "--set", "servo.bandwidth_hz=22", "--set",
         "duration=2.0", "--json", "-"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    ov = json.loads(r.stdout)["settings"]["overrides"]
    assert ov["servo.dead_time"] == 0.01 and float(ov["servo.bandwidth_hz"]) == 22.0


def test_the_tuning_environment_trains_on_the_calibrated_servo(tmp_path):
    from admitgym.envs.limiter_tuning import LimiterTuningEnv

    cal = identified(tmp_path, dead_time=0.0071, bandwidth=18.0)
    env = LimiterTuningEnv(calibration=cal)
    contexts = [env.reset(seed=s)[1]["context"] for s in range(8)]
    assert {c["dead_time"] for c in contexts} == {0.007}
    assert {c["bandwidth_hz"] for c in contexts} == {18.0}
    assert len({c["pole_stiffness"] for c in contexts}) > 1  # the rest is still randomised
    assert env.overrides_for(env.context)["servo.accel_limit"] == 5.0


def test_train_refuses_a_bad_calibration_before_running(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("kind: nope\n")
    r = subprocess.run(
        [sys.executable, "-m", "admitgym", "train", "--config", str(ROOT / "configs/train/quick.yaml"),
         "--calibration", str(bad), "--out", str(tmp_path / "run")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2 and "kind" in r.stderr and not (tmp_path / "run").exists()


def test_a_calibrate_file_gives_its_overrides_and_a_bad_key_is_named(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("kind: twin-calibration\nschema_version: 1\nservo: {dead_time: 0.0062}\n"
                    "overrides: {world.pole_stiffness: 2.0e5, robot.frictionloss: [2, 0, 0, 0, 0, 0]}\n")  # fmt: skip
    ov = calibration_overrides(path)
    assert ov == {"servo.dead_time": 0.006, "world.pole_stiffness": 2.0e5, "robot.frictionloss": [2.0, 0, 0, 0, 0, 0]}
    path.write_text("kind: twin-calibration\nschema_version: 1\nservo: {}\noverrides: {world.pole_stiff: 1}\n")
    with pytest.raises(ConfigError, match=r"world\.pole_stiff"):
        calibration_overrides(path)
