"""The emulated control script: loading, the command register's handshake, stops, the watchdog."""

from __future__ import annotations

import pytest

from admitgym.hardware.emulator.events import EventLog, read_events
from admitgym.hardware.emulator.physics import KinematicPhysics
from admitgym.hardware.emulator.script import (
    CMD_SET_WATCHDOG,
    CMD_SPEEDJ,
    CMD_SPEEDSTOP,
    CMD_STOP_SCRIPT,
    DONE,
    EXECUTING,
    READY,
    ScriptProgram,
)
from admitgym.hardware.emulator.state import (
    RUNTIME_PAUSED,
    RUNTIME_PLAYING,
    RUNTIME_STOPPED,
    STOP_DECEL,
    ControllerState,
)


def script(offset_line: str) -> str:
    return f"def rtde_control():\n  global reg_offset_int = # int register offset\n{offset_line}\nend\n"


def loaded(offset: int = 0, log: str | None = None) -> ScriptProgram:
    program = ScriptProgram(ControllerState(KinematicPhysics({"servo.bandwidth_hz": 0}), EventLog(log)))
    program.load(script(f"{offset}    global reg_offset_float = 24"))
    return program


def command(p: ScriptProgram, cmd: int, *doubles: float) -> None:
    o = p.state.reg_offset
    p.state.in_int[o] = cmd
    p.state.in_double[o : o + len(doubles)] = list(doubles)
    p.cycle()


@pytest.mark.parametrize("offset", [0, 24])
def test_loading_reads_the_register_offset_and_starts_the_program(offset):
    p = loaded(offset)
    s = p.state
    assert s.reg_offset == offset and s.runtime_state == RUNTIME_PLAYING and s.robot_status_bits & 2
    assert s.out_int[offset] == READY and s.watchdog_hz == 0.0
    command(p, CMD_SPEEDJ, 0.1, -0.2, 0.3, 0, 0, 0.5, 4.0, 0.002)
    assert s.v_cmd == [0.1, -0.2, 0.3, 0, 0, 0.5] and s.accel == 4.0 and s.out_int[offset] == READY


def test_speedstop_runs_once_and_is_done_at_standstill():
    p = loaded()
    s = p.state
    command(p, CMD_SPEEDJ, 0.2, 0, 0, 0, 0, 0, 10.0, 0.002)
    for _ in range(10):
        s.physics.tick(s.v_cmd, s.accel)
    command(p, CMD_SPEEDSTOP, 5.0)
    assert s.v_cmd == [0.0] * 6 and s.accel == 5.0 and s.out_int[0] == EXECUTING
    steps = 0
    while s.out_int[0] != DONE:
        s.physics.tick(s.v_cmd, s.accel)
        p.cycle()
        steps += 1
        assert steps < 100
    # the old command for the dead time (3 cycles, v_r reaches 0.2 rad/s), then 0.2 rad/s at 5 rad/s^2: 20 cycles
    assert 20 <= steps <= 24 and max(abs(v) for v in s.physics.target_qd) == 0.0
    command(p, 0)
    assert s.out_int[0] == READY and not p.executing


def test_a_speedstop_without_deceleration_uses_the_stop_deceleration():
    p = loaded()
    command(p, CMD_SPEEDSTOP, 0.0)
    assert p.state.accel == STOP_DECEL


def test_setwatchdog_and_stopscript():
    p = loaded()
    s = p.state
    s.ticks_since_input = 7
    command(p, CMD_SET_WATCHDOG, 25.0)
    assert s.watchdog_hz == 25.0 and s.ticks_since_input == 0 and s.out_int[0] == DONE
    command(p, CMD_SPEEDJ, 0.1, 0, 0, 0, 0, 0, 1.0, 0.002)
    command(p, CMD_STOP_SCRIPT)
    assert s.runtime_state == RUNTIME_STOPPED and s.v_cmd == [0.0] * 6 and not s.robot_status_bits & 2


@pytest.mark.parametrize("runtime", [RUNTIME_PLAYING, RUNTIME_PAUSED])
def test_the_watchdog_ends_the_program_after_one_period_of_silence(runtime, tmp_path):
    p = loaded(log=str(tmp_path / "events.jsonl"))
    s = p.state
    s.watchdog_hz, s.v_cmd, s.runtime_state = 50.0, [0.1] * 6, runtime
    s.ticks_since_input = 10  # 20 ms = 1/50 Hz: not yet longer than a period
    p.check_watchdog()
    assert s.runtime_state == runtime
    s.ticks_since_input = 11
    p.check_watchdog()
    assert s.runtime_state == RUNTIME_STOPPED and s.v_cmd == [0.0] * 6
    end = [e for e in read_events(str(tmp_path / "events.jsonl")) if e["event"] == "program_end"]
    assert len(end) == 1 and end[0]["why"] == "watchdog"
    assert end[0]["was"] == ("paused" if runtime == RUNTIME_PAUSED else "playing")


def test_no_watchdog_until_the_program_sets_one():
    p = loaded()
    p.state.ticks_since_input = 10**6
    p.check_watchdog()
    assert p.state.runtime_state == RUNTIME_PLAYING
    p.state.watchdog_hz = 100.0
    p.start()  # a restarted program, as after ur_rtde's reconnect
    assert p.state.watchdog_hz == 0.0


def test_inputs_while_frozen_are_counted_never_applied():
    p = loaded()
    p.received_while_frozen({"input_int_register_0": CMD_SPEEDJ, "input_double_register_0": 0.5})
    assert p.state.stats.frozen_inputs == 1 and p.state.in_int[0] == 0 and p.state.in_double[0] == 0.0
