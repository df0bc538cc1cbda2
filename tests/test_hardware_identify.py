"""``admitgym identify`` recovers the emulator's dead time; the estimators on synthetic records."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest
import yaml

from admitgym.hardware.emulator.physics import KinematicPhysics
from admitgym.hardware.emulator.process import EmulatorProcess
from admitgym.hardware.identify import PERIOD_S, Record, command_profile, dead_times, servo_bandwidth


def synthetic(dead_time, bandwidth_hz):
    """What a client would record from the kinematic physics, sample k read before command k is sent."""
    ph = KinematicPhysics({"servo.dead_time": dead_time, "servo.bandwidth_hz": bandwidth_hz})
    rec = Record()
    for k, v in enumerate(command_profile(0.1, 0.1, 1.0)):
        rec.t.append(k * PERIOD_S)
        rec.target.append(ph.target_qd[0])
        rec.actual.append(ph.qd[0])
        rec.cmd.append(v)
        ph.tick([v, 0, 0, 0, 0, 0], 5.0)
    return rec


@pytest.mark.parametrize("dead_time", [0.0, 0.004, 0.006, 0.012])
def test_dead_time_from_step_edges(dead_time):
    est = dead_times(synthetic(dead_time, 30.0))
    assert len(est) == 4
    assert all(abs(e - dead_time) < 1e-9 for e in est)


@pytest.mark.parametrize("bw", [5.0, 30.0])
def test_servo_bandwidth(bw):
    found, rms = servo_bandwidth(synthetic(0.006, bw))
    assert abs(found - bw) / bw < 0.05 and rms < 1e-3


@pytest.mark.parametrize(("dead_time", "host"), [(0.006, "127.0.41.1"), (0.012, "127.0.41.2")])
def test_identify_against_the_emulator(tmp_path, dead_time, host):
    out_path = tmp_path / "cal.yaml"
    with EmulatorProcess(host, settings=[f"servo.dead_time={dead_time}", "servo.bandwidth_hz=20"], duration_s=40):
        out = subprocess.run([sys.executable, "-m", "admitgym", "identify", "--robot", host, "--joint", "0",
                              "--out", str(out_path), "--watchdog-hz", "20", "--stall-timeout", "0.5"],
                             capture_output=True, text=True, timeout=60)  # fmt: skip
    assert out.returncode == 0, out.stderr
    cal = yaml.safe_load(out_path.read_text())
    assert abs(cal["servo"]["dead_time"] - dead_time) <= PERIOD_S  # within one 2 ms cycle
    assert cal["servo"]["accel_limit"] == 5.0 and math.isclose(cal["servo"]["bandwidth_hz"], 20, rel_tol=0.2)
    # 4 edges; those whose ramp a stale sample's zero command disturbed are dropped (a loaded machine drops more)
    assert cal["identification"]["joint"] == 0 and 1 <= len(cal["identification"]["dead_time_edges_s"]) <= 4


def test_identify_refuses_bad_arguments():
    out = subprocess.run([sys.executable, "-m", "admitgym", "identify", "--robot", "127.0.41.9", "--joint", "6"],
                         capture_output=True, text=True, timeout=30)  # fmt: skip
    assert out.returncode == 2 and "--joint 6" in out.stderr
