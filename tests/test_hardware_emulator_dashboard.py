"""The emulator's dashboard: each command's reply, its effect on the program, unknown commands, the line protocol."""

from __future__ import annotations

import re
import socket
import threading

import pytest

from admitgym.hardware.emulator.dashboard import COMMANDS_SENT_BY_UR_RTDE, WELCOME, Dashboard
from admitgym.hardware.emulator.events import EventLog
from admitgym.hardware.emulator.physics import KinematicPhysics
from admitgym.hardware.emulator.script import ScriptProgram
from admitgym.hardware.emulator.state import (
    RUNTIME_PLAYING,
    RUNTIME_STOPPED,
    SAFETY_NORMAL,
    SAFETY_PROTECTIVE,
    SAFETY_REDUCED,
    SAFETY_ROBOT_ESTOP,
    SAFETY_SAFEGUARD,
    ControllerState,
)

SCRIPT = "def rtde_control():\n  global reg_offset_int = # int register offset\n0\nend\n"


def make(tmp_path=None) -> Dashboard:
    log = EventLog(str(tmp_path / "ev.jsonl") if tmp_path else None)
    state = ControllerState(KinematicPhysics(), log)
    return Dashboard(state, ScriptProgram(state))


@pytest.mark.parametrize(
    ("command", "reply"),
    [
        ("is in remote control", "true"),
        ("robotmode", "Robotmode: RUNNING"),
        ("quit", "Disconnected"),
        ("power on", "Powering on"),
        ("brake release", "Brake releasing"),
        ("unlock protective stop", "Protective stop releasing"),
        ("close safety popup", "closing popup"),
        ("close popup", "closing popup"),
    ],
)
def test_fixed_replies(command, reply):
    d = make()
    assert d.reply(command) == reply
    assert d.reply(command.upper()) == reply  # the dashboard ignores case


def test_the_version_and_serial_satisfy_the_client():
    """ur_rtde requires a 4-part version in PolyscopeVersion's reply and an all-digit serial."""
    d = make()
    assert re.search(r"\d+\.\d+\.\d+\.\d+", d.reply("PolyscopeVersion"))
    assert d.reply("PolyscopeVersion").startswith("URSoftware 5.11")
    assert d.reply("get serial number").isdigit()


def test_play_without_a_script_fails_and_with_one_starts_the_program():
    d = make()
    assert d.reply("play") == "Failed to execute: play"
    assert d.state.runtime_state == RUNTIME_STOPPED
    d.state.script = SCRIPT
    assert d.reply("play") == "Starting program"
    assert d.state.runtime_state == RUNTIME_PLAYING and d.state.out_int[0] == 1  # ready for a command


def test_stop_ends_the_program_and_its_speedj():
    d = make()
    d.program.load(SCRIPT)
    d.state.v_cmd = [0.3] * 6
    assert (d.reply("programstate"), d.reply("running")) == ("PLAYING rtde_control", "Program running: true")
    assert d.reply("stop") == "Stopped"  # ur_rtde requires exactly this
    assert d.state.runtime_state == RUNTIME_STOPPED and d.state.v_cmd == [0.0] * 6
    assert d.state.robot_status_bits & 2 == 0
    assert (d.reply("programstate"), d.reply("running")) == ("STOPPED rtde_control", "Program running: false")


@pytest.mark.parametrize(
    ("mode", "name"),
    [
        (SAFETY_NORMAL, "NORMAL"),
        (SAFETY_REDUCED, "REDUCED"),
        (SAFETY_PROTECTIVE, "PROTECTIVE_STOP"),
        (SAFETY_SAFEGUARD, "SAFEGUARD_STOP"),
        (SAFETY_ROBOT_ESTOP, "ROBOT_EMERGENCY_STOP"),
    ],
)
def test_safety_status_names_the_mode(mode, name):
    d = make()
    d.state.safety_mode = mode
    assert d.reply("safetystatus") == d.reply("safetymode") == f"Safetystatus: {name}"


def test_an_unknown_command_is_not_understood_and_changes_nothing(tmp_path):
    d = make(tmp_path)
    d.program.load(SCRIPT)
    before = (d.state.runtime_state, d.state.out_int[:3], d.state.safety_mode)
    assert d.reply("Hello There") == "could not understand: 'Hello There'"  # quoted as sent
    assert d.reply("") == "could not understand: ''"
    assert d.reply("stop now") == "could not understand: 'stop now'"  # no prefix matching
    assert (d.state.runtime_state, d.state.out_int[:3], d.state.safety_mode) == before
    d.state.log.close()
    assert (tmp_path / "ev.jsonl").read_text().count('"event": "dashboard"') == 3  # every command is logged


def test_the_table_answers_every_command_ur_rtde_sends():
    d = make()
    for command in COMMANDS_SENT_BY_UR_RTDE:
        assert command.lower() in d.commands
        assert not d.reply(command).startswith("could not understand")


def test_serve_greets_then_answers_line_by_line_across_chunks():
    d = make()
    ours, peer = socket.socketpair()
    t = threading.Thread(target=d.serve, args=(ours,), daemon=True)
    t.start()
    peer.settimeout(5)
    assert peer.recv(len(WELCOME)) == WELCOME
    peer.sendall(b"robotm")
    peer.sendall(b"ode\r\nget serial number\nnope\n")  # a line split over two sends; CRLF stripped
    want = b"Robotmode: RUNNING\n20205500000\ncould not understand: 'nope'\n"
    got = b""
    while len(got) < len(want):
        got += peer.recv(4096)
    assert got == want
    peer.close()
    t.join(5)
    assert not t.is_alive()  # the peer's close ends the session
