"""``admitgym run`` end to end: the real ur_rtde client against the emulator, each fault, each refusal."""

from __future__ import annotations

import csv
import signal
import socket
import subprocess
import sys
import time

import pytest

from admitgym.hardware.emulator.process import EmulatorProcess

PROFILE = "configs/profiles/paper-table1.yaml"
V_MAX = 1.5  # the profile's V
# the shared 2-core test machine stalls now and then; overruns get their own test
LENIENT = ["--max-overruns", "200", "--watchdog-hz", "5", "--stall-timeout", "0.5"]


def admitgym_run(host, *extra, timeout=40, log=None):
    argv = [sys.executable, "-m", "admitgym", "run", "--profile", PROFILE, "--robot", host, *extra]
    if log:
        argv += ["--log", str(log)]
    t0 = time.monotonic()
    out = subprocess.run(argv, capture_output=True, text=True, timeout=timeout)
    return out, time.monotonic() - t0


def rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


@pytest.fixture
def pd_file(tmp_path):
    p = tmp_path / "pd.csv"
    p.write_text("time,pd0\n0,-2.67\n0.2,-2.67\n0.7,-2.5\n")  # move 0.17 rad: speedJ well away from zero
    return p


def test_a_run_of_a_few_seconds(tmp_path, pd_file):
    host = "127.0.31.1"
    log = tmp_path / "run.csv"
    with EmulatorProcess(host, duration_s=30) as emu:
        out, _ = admitgym_run(host, "--duration", "3", "--pd", str(pd_file), *LENIENT, log=log)
        assert out.returncode == 0, out.stderr
    ev = emu.events()
    summary = next(e for e in ev if e["event"] == "summary")
    assert 400 <= summary["speedj_rate_hz"] <= 550  # speedJ at about 500 Hz (less when the machine is loaded)
    assert 0.01 < summary["speedj_max_abs_qd"] <= V_MAX
    names = [e["event"] for e in ev]
    assert names.index("speedStop") < names.index("stopScript")  # speedStop at the end
    assert "watchdog" in names
    table = rows(log)
    assert abs(len(table) - summary["speedj_count"]) <= 2  # a row per cycle
    assert float(table[-1]["q0"]) == pytest.approx(-2.5, abs=0.05)  # it followed p_d
    assert all(abs(float(r["v_cmd0"])) <= V_MAX for r in table)
    assert "cycles" in out.stdout and "torque estimate std" in out.stdout and "p99.9" in out.stdout


@pytest.mark.parametrize(
    ("fault", "status", "message"),
    [
        ("protective_stop@0.6", 4, "protective stop"),
        ("emergency_stop@0.6", 5, "emergency stop"),
        ("drop@0.6", 6, "connection lost"),
        ("freeze@0.6", 6, "connection lost"),
    ],
)
def test_each_fault_stops_the_arm(tmp_path, fault, status, message):
    host = f"127.0.32.{1 + ['p', 'e', 'd', 'f'].index(fault[0])}"
    log = tmp_path / "run.csv"
    with EmulatorProcess(host, faults=[fault], duration_s=30) as emu:
        out, took = admitgym_run(host, "--duration", "20", *LENIENT, log=log)
    assert out.returncode == status, out.stderr
    lines = [ln for ln in out.stderr.splitlines() if ln.startswith("admitgym run:")]
    assert len(lines) == 1 and message in lines[0]
    assert took < 8  # it stopped on the fault, not at --duration
    ev = emu.events()
    t_fault = next(e["t"] for e in ev if e["event"] == "fault")
    after = [e for e in ev if e["t"] >= t_fault]
    # the arm stops: the emulator sees speedStop, its program ends, or the connection closes
    stops = [e for e in after if e["event"] in ("speedStop", "program_end", "rtde_disconnect")]
    assert stops and stops[0]["t"] - t_fault < 0.5
    table = rows(log)
    assert len(table) > 200  # everything up to the fault was logged


def test_latency_does_not_stop_a_run():
    host = "127.0.33.1"
    with EmulatorProcess(host, faults=["latency@0.3"], settings=["fault.latency=0.02"], duration_s=30) as emu:
        out, _ = admitgym_run(host, "--duration", "1.5", *LENIENT)
    assert out.returncode == 0, out.stderr
    assert "speedStop" in [e["event"] for e in emu.events()]


def test_nothing_listening_is_a_clear_error_at_once():
    out, took = admitgym_run("127.0.34.1", "--duration", "1")
    assert out.returncode == 2 and took < 5
    assert "nothing listens on 127.0.34.1:30004" in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_a_frozen_peer_gives_up_within_the_deadline():
    host = "127.0.35.1"
    with EmulatorProcess(host, faults=["freeze@0"], duration_s=30):
        out, took = admitgym_run(host, "--duration", "1", "--connect-timeout", "1.5")
    assert out.returncode == 2 and took < 5
    assert "did not answer an RTDE request within 1.5 s" in out.stderr


def test_a_silent_listener_gives_up_too():
    # a bare socket that accepts and never answers (the kernel completes the handshake)
    srv = socket.socket()
    srv.bind(("127.0.35.2", 30004))
    srv.listen(4)
    try:
        out, took = admitgym_run("127.0.35.2", "--connect-timeout", "1")
    finally:
        srv.close()
    assert out.returncode == 2 and took < 4 and "did not answer" in out.stderr


def test_a_bad_profile_is_refused_before_connecting(tmp_path):
    host = "127.0.36.1"
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(PROFILE).read().replace("P: [0.015]", "P: [-0.015]"))
    with EmulatorProcess(host, duration_s=30) as emu:
        out = subprocess.run([sys.executable, "-m", "admitgym", "run", "--profile", str(bad), "--robot", host],
                             capture_output=True, text=True, timeout=30)  # fmt: skip
        time.sleep(0.2)
        assert not emu.events("rtde_connect")
    assert out.returncode == 2 and "P" in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_sigint_stops_cleanly(tmp_path):
    host = "127.0.37.1"
    log = tmp_path / "run.csv"
    with EmulatorProcess(host, duration_s=30) as emu:
        argv = [sys.executable, "-m", "admitgym", "run", "--profile", PROFILE, "--robot", host, "--log", str(log),
                *LENIENT]  # fmt: skip
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and not emu.events("speedStop"):
            if emu.events("command_first_seen") and len(open(log).read().splitlines()) > 300:
                break
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=15)
    assert proc.returncode == 130 and "stopped by SIGINT" in err
    names = [e["event"] for e in emu.events()]
    assert names.index("speedStop") < names.index("stopScript")
    assert len(rows(log)) > 290


def test_repeated_overruns_end_the_run():
    host = "127.0.38.1"
    with EmulatorProcess(host, duration_s=30) as emu:
        argv = [sys.executable, "-m", "admitgym", "run", "--profile", PROFILE, "--robot", host, "--duration", "10",
                "--max-overruns", "2"]  # fmt: skip
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and not emu.events("watchdog"):
            time.sleep(0.05)
        time.sleep(0.1)
        for _ in range(4):  # stall the loop for 10 ms, four times within a second
            proc.send_signal(signal.SIGSTOP)
            time.sleep(0.01)
            proc.send_signal(signal.SIGCONT)
            time.sleep(0.1)
        _, err = proc.communicate(timeout=15)
    assert proc.returncode == 7 and "cycle overruns within 1 s (bound 2)" in err
    assert "speedStop" in [e["event"] for e in emu.events()]
