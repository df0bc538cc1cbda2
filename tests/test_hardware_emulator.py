"""The loopback UR controller emulator with the real, unmodified ur_rtde client."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

from admitgym.errors import ConfigError
from admitgym.hardware.emulator import KinematicPhysics, check_loopback, parse_fault
from admitgym.hardware.emulator.process import EmulatorProcess
from admitgym.hardware.emulator.protocol import rtde_type

HOST = "127.0.21.1"


def test_loopback_only():
    assert check_loopback("localhost") == "127.0.0.1" and check_loopback("127.3.4.5") == "127.3.4.5"
    for bad in ("0.0.0.0", "192.168.1.10", "::1", "robot.local"):
        with pytest.raises(ConfigError, match="loopback"):
            check_loopback(bad)
    out = subprocess.run([sys.executable, "-m", "admitgym", "emulate", "--host", "0.0.0.0", "--duration", "1"],
                         capture_output=True, text=True, timeout=30)  # fmt: skip
    assert out.returncode == 2 and "loopback" in out.stderr and "READY" not in out.stdout


def test_fault_parsing():
    assert parse_fault("drop@1.5").kind == "drop" and parse_fault("freeze@0").at_s == 0.0
    for bad in ("drop", "explode@1", "drop@soon", "drop@-1"):
        with pytest.raises(ConfigError, match="--fault"):
            parse_fault(bad)


def test_types_match_the_rtde_guide():
    assert rtde_type("actual_q") == "VECTOR6D" and rtde_type("joint_mode") == "VECTOR6INT32"
    assert rtde_type("payload_cog") == "VECTOR3D" and rtde_type("runtime_state") == "UINT32"
    assert rtde_type("actual_digital_input_bits") == "UINT64" and rtde_type("output_int_register_12") == "INT32"
    assert rtde_type("no_such_thing") == "NOT_FOUND"


def test_kinematic_physics_dead_time_and_ramp():
    ph = KinematicPhysics({"servo.dead_time": 0.006, "servo.bandwidth_hz": 0})
    ph.tick([1.0, 0, 0, 0, 0, 0], 5.0)
    ph.tick([1.0, 0, 0, 0, 0, 0], 5.0)
    ph.tick([1.0, 0, 0, 0, 0, 0], 5.0)
    assert ph.target_qd[0] == 0.0  # three cycles of dead time
    ph.tick([1.0, 0, 0, 0, 0, 0], 5.0)
    assert ph.target_qd[0] == pytest.approx(5.0 * 0.002)  # then the A* ramp
    with pytest.raises(ConfigError, match="unknown key"):
        KinematicPhysics({"servo.deadtime": 0.006})


def test_real_client_speedj_speedstop_stopscript(tmp_path):
    code = f"""
import time, rtde_control, rtde_receive
r = rtde_receive.RTDEReceiveInterface("{HOST}")
c = rtde_control.RTDEControlInterface("{HOST}")
q0 = r.getActualQ()[0]
assert c.setWatchdog(25.0)
for i in range(250):
    t = c.initPeriod()
    assert c.speedJ([0.2, 0, 0, 0, 0, 0], 5.0, 0.002)
    c.waitPeriod(t)
print("QD", r.getTargetQd()[0], "DQ", r.getActualQ()[0] - q0, "RT", r.getRuntimeState())
assert c.speedStop(10.0)
c.stopScript()
c.disconnect(); r.disconnect()
"""
    with EmulatorProcess(HOST, settings=["servo.bandwidth_hz=0"], duration_s=30) as emu:
        t0 = time.monotonic()
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
        assert out.returncode == 0, out.stderr
        assert time.monotonic() - t0 < 10
    ev = emu.events()  # complete once the emulator has stopped (its summary is the last line)
    fields = out.stdout.split()
    qd, dq, rt = float(fields[1]), float(fields[3]), int(fields[5])
    assert qd == pytest.approx(0.2)  # ramped up at 5 rad/s^2 within 40 ms and held
    assert 0.07 < dq < 0.11 and rt == 2  # about 0.2 rad/s for 0.5 s
    names = [e["event"] for e in ev]
    for expected in ("program_start", "watchdog", "speedStop", "stopScript", "program_end"):
        assert expected in names
    assert names.index("speedStop") < names.index("stopScript")
    summary = next(e for e in ev if e["event"] == "summary")
    assert 240 <= summary["speedj_count"] <= 260 and summary["speedj_max_abs_qd"] == pytest.approx(0.2)
    assert 200 < summary["speedj_rate_hz"] < 560  # the client's own loop: about 500 Hz on an idle machine
    assert next(e for e in ev if e["event"] == "watchdog")["min_frequency"] == 25.0


def test_watchdog_stops_the_program_when_the_client_goes_silent():
    code = f"""
import time, rtde_control
c = rtde_control.RTDEControlInterface("{HOST}")
c.setWatchdog(50.0)
c.speedJ([0.1, 0, 0, 0, 0, 0], 5.0, 0.002)
time.sleep(0.3)
print("RUNNING", c.isProgramRunning())
"""
    with EmulatorProcess(HOST, duration_s=30) as emu:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=30)
        ev = emu.events()
    assert "RUNNING False" in out.stdout, out.stdout + out.stderr
    expired = [e for e in ev if e["event"] == "watchdog_expired"]
    start = next(e for e in ev if e["event"] == "command_first_seen" and e["name"] == "speedJ")
    assert expired and 0.015 <= expired[0]["t"] - start["t"] <= 0.1  # 1/50 Hz after the last input


def test_duration_bounds_the_emulator():
    t0 = time.monotonic()
    emu = EmulatorProcess(HOST, duration_s=1.0).start()
    assert emu.proc.wait(10) == 0 and time.monotonic() - t0 < 8
    assert emu.events("duration_reached")


def test_a_new_program_has_no_watchdog():
    """As on a real controller: a program (re)started, e.g. by ur_rtde's reconnect, runs without a watchdog."""
    from admitgym.hardware.emulator.server import Emulator

    emu = Emulator("127.0.39.9", KinematicPhysics())
    emu.watchdog_hz = 100.0
    emu._start_program()
    assert emu.watchdog_hz == 0.0


def test_an_input_register_held_by_another_connection_is_in_use():
    """A second RTDE client asking for ur_rtde's command register gets IN_USE, as from a real controller; the
    independent speedStop says so instead of claiming it was sent."""
    from admitgym.hardware.robot import rtde_speed_stop

    with EmulatorProcess("127.0.39.10", duration_s=30) as emu:
        assert rtde_speed_stop(emu.host) == "sent"  # nobody holds it
        time.sleep(0.3)  # until the emulator has seen that connection close
        import socket
        import struct

        from admitgym.hardware.robot import _recv_message

        with socket.create_connection((emu.host, 30004), timeout=2) as sock:
            sock.sendall(struct.pack(">HBH", 5, ord("V"), 2))
            _recv_message(sock)
            names = b"input_int_register_0,input_double_register_0"
            sock.sendall(struct.pack(">HB", 3 + len(names), ord("I")) + names)
            while _recv_message(sock)[0] != ord("I"):
                pass
            out = rtde_speed_stop(emu.host)
    assert out.startswith("refused") and "IN_USE" in out


def test_the_twin_s_hand_waits_for_the_client_s_first_program():
    # the emulator starts long before a client: the hand's script (t_attach ...) counts from the first program
    from admitgym.hardware.emulator.twin_physics import TwinPhysics

    keys = {"world.hand.path": "push_hold_release", "world.hand.t_attach": 0.1, "world.hand.t_push_end": 0.2,
            "world.hand.t_hold_end": 0.3}  # fmt: skip
    phys = TwinPhysics("contact", keys)
    for _ in range(100):  # 0.2 s before any program: past t_attach, no hand
        phys.tick([0.0] * 6, 5.0)
        assert not phys.hand_attached
    phys.program_started()
    attached = []
    for _ in range(200):
        phys.tick([0.0] * 6, 5.0)
        attached.append(phys.hand_attached)
    phys.program_started()  # a later program (a reconnect) does not restart the script
    phys.tick([0.0] * 6, 5.0)
    assert not phys.hand_attached
    on = [i for i, a in enumerate(attached) if a]  # tick i ends at 2 (i + 1) ms after the program start
    assert on and on[0] == 50 and on[-1] == 149 and len(on) == 100, (on[:3], on[-3:])
    assert not phys.in_contact
