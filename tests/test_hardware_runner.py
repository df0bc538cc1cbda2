"""The 500 Hz runner against a scripted fake robot: clipping to V, every fault, signals, the log."""

from __future__ import annotations

import dataclasses
import math
import os
import signal
import time

import numpy as np
import pytest

from admitgym import profile as profiles
from admitgym.control import LimiterParams
from admitgym.errors import ConfigError
from admitgym.hardware.gravity import gravity_torques
from admitgym.hardware.log import CycleLog, header
from admitgym.hardware.runner import FAULTS, FileReference, HoldReference, Runner, check_joints

KT = np.array([18.0, 18.0, 9.5, 4.0, 4.0, 4.0])
Q0 = [-2.67, -1.6, 1.6, -1.57, -1.57, 0.0]


@pytest.fixture
def prof():
    return profiles.load("configs/profiles/paper-table1.yaml")


class FakeRobot:
    """Readings from ``script(k, robot)`` (may change q, current, bits, ts); records every speedJ."""

    abandoned = False

    def __init__(self, script=None, period_s=0.0):
        self.k = 0
        self.q = list(Q0)
        self.current = (gravity_torques(self.q) / KT).tolist()
        self.bits = 1
        self.ts = 0.0
        self.script = script or (lambda k, r: None)
        self.sent: list[list[float]] = []
        self.period_s = period_s
        self.stopped_with = None
        self.watchdog = None
        self.speedj_ok = True
        self.link_up = True

    def connected(self):
        return self.link_up

    def actual_q(self):
        self.script(self.k, self)
        self.k += 1
        self.ts += 0.002
        return self.q

    def actual_current(self):
        return self.current

    def timestamp(self):
        return self.ts

    def safety_bits(self):
        return self.bits

    def speed_j(self, v, a, t):
        self.sent.append(list(v))
        return self.speedj_ok

    def init_period(self):
        return time.perf_counter()

    def wait_period(self, t0):
        while time.perf_counter() < t0 + self.period_s:
            pass

    def set_watchdog(self, hz):
        self.watchdog = hz
        return True

    def stop(self, stream_alive=True):
        self.stopped_with = stream_alive
        return {"speedStop": 0.0}


def run(prof, robot, **kw):
    kw.setdefault("max_cycles", 100)
    kw.setdefault("max_overruns", 1000)  # this shared 2-core VM stalls now and then; tested on its own below
    return Runner(prof, robot, kw.pop("reference", HoldReference()), **kw).run()


def test_completes_and_stops(prof, tmp_path):
    rb = FakeRobot()
    log = CycleLog(str(tmp_path / "log.csv"), [0])
    res = run(prof, rb, log=log)
    assert res.reason == "completed" and res.exit_status == 0
    assert res.cycles == 100 and len(rb.sent) == res.cycles
    assert rb.stopped_with is True and rb.watchdog == 20.0
    rows = (tmp_path / "log.csv").read_text().splitlines()
    assert rows[0].split(",") == header([0]) and len(rows) == res.cycles + 1
    assert all(v == 0.0 for v in rb.sent[-1])  # no force, hold: at rest
    assert "torque estimate std" in res.summary([0]) and "p99.9" in res.summary([0])


def test_commanded_speed_never_exceeds_v(prof):
    # the linear variant has no limits: a large external torque makes it ask for far more than V
    lin = dataclasses.replace(prof, variant="linear")

    def push(k, r):
        r.current = ((gravity_torques(r.q) - np.array([10.0, 0, 0, 0, 0, 0])) / KT).tolist()

    rb = FakeRobot(push)
    res = run(lin, rb, max_cycles=100)
    v_max = float(prof.params.arrays(1)["V"][0])
    sent = np.array(rb.sent)
    assert res.reason == "completed"
    assert np.abs(sent[:, 0]).max() == pytest.approx(v_max)  # it did saturate
    assert np.all(np.abs(sent[:, 0]) <= v_max) and np.all(sent[:, 1:] == 0)


def test_push_moves_the_joint_the_right_way(prof):
    def push(k, r):
        r.current = ((gravity_torques(r.q) - np.array([10.0, 0, 0, 0, 0, 0])) / KT).tolist()

    rb = FakeRobot(push)
    run(prof, rb, max_cycles=50)
    assert rb.sent[-1][0] > 0  # f > 0 (a push in +q) moves the joint in +q


@pytest.mark.parametrize(
    ("name", "script", "reason", "alive"),
    [
        ("nan", lambda k, r: r.q.__setitem__(2, math.nan) if k == 20 else None, "non_finite", True),
        ("inf current", lambda k, r: r.current.__setitem__(0, math.inf) if k == 20 else None, "non_finite", True),
        ("protective", lambda k, r: setattr(r, "bits", 1 << 2) if k == 20 else None, "protective_stop", True),
        ("estop", lambda k, r: setattr(r, "bits", 1 << 7) if k == 20 else None, "emergency_stop", True),
        ("limit", lambda k, r: r.q.__setitem__(1, 6.5) if k == 20 else None, "joint_limit", True),
        ("stalled", lambda k, r: setattr(r, "ts", 1.0) if k >= 20 else None, "connection_lost", False),
    ],
)
def test_faults_stop_the_arm(prof, name, script, reason, alive):
    rb = FakeRobot(script)
    messages = []
    res = run(prof, rb, max_cycles=1000, on_fault=lambda r, m: messages.append((r, m)))
    assert res.reason == reason and res.exit_status == FAULTS[reason] != 0
    assert messages == [(reason, res.message)] and "\n" not in res.message
    assert rb.stopped_with is alive
    assert res.cycles < 100  # it stopped, not the duration


def test_lost_connection_raises_in_a_getter(prof):
    def boom(k, r):
        if k == 10:
            raise RuntimeError("RTDE receive: not connected")

    res = run(prof, FakeRobot(boom), max_cycles=1000)
    assert res.reason == "connection_lost" and "not connected" in res.message


def test_refused_speedj(prof):
    rb = FakeRobot()
    rb.speedj_ok = False
    res = run(prof, rb)
    assert res.reason == "speedj_refused" and res.cycles == 0


def test_speedj_failing_on_a_dropped_link_is_a_lost_connection(prof):
    rb = FakeRobot()
    rb.speedj_ok = False
    rb.link_up = False
    res = run(prof, rb)
    assert res.reason == "connection_lost" and res.exit_status == 6 and rb.stopped_with is False


def test_refused_speedj_during_a_safety_stop_names_the_stop(prof):
    rb = FakeRobot()
    rb.speedj_ok = False
    rb.speed_j = lambda v, a, t: setattr(rb, "bits", 1 << 7)  # the control stream saw the e-stop first
    res = run(prof, rb)
    assert res.reason == "emergency_stop" and res.exit_status == 5


def test_repeated_overruns(prof):
    rb = FakeRobot(period_s=0.0)
    rb.wait_period = lambda t0: time.sleep(0.005)  # every cycle 5 ms: all overruns
    res = run(prof, rb, max_cycles=1000, max_overruns=5)
    assert res.reason == "overruns" and res.overruns == 6


def test_sigint_stops_cleanly(prof, tmp_path):
    def interrupt(k, r):
        if k == 30:
            os.kill(os.getpid(), signal.SIGINT)

    rb = FakeRobot(interrupt)
    res = run(prof, rb, max_cycles=1000, log=CycleLog(str(tmp_path / "l.csv"), [0]))
    assert res.reason == "sigint" and res.exit_status == 130 and rb.stopped_with is True
    assert 25 <= res.cycles <= 32
    assert len((tmp_path / "l.csv").read_text().splitlines()) == res.cycles + 1
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_log_is_flushed_every_cycle(prof, tmp_path):
    path = tmp_path / "l.csv"
    seen = []
    rb = FakeRobot(lambda k, r: seen.append(len(path.read_text().splitlines())) if k in (10, 50) else None)
    run(prof, rb, max_cycles=75, log=CycleLog(str(path), [0]))
    assert seen == [10, 50]  # header + every completed cycle, readable while the run goes on


def test_file_reference(tmp_path):
    p = tmp_path / "pd.csv"
    p.write_text("time,pd0\n0,-2.67\n1,-2.67\n2,-2.68\n")
    ref = FileReference(str(p), 1)
    assert ref(0.5) == [-2.67] and ref(1.5)[0] == pytest.approx(-2.675) and ref(9) == [-2.68]
    p.write_text("time,pd0\n0,1\n0,2\n")
    with pytest.raises(ConfigError, match="increase"):
        FileReference(str(p), 1)
    with pytest.raises(ConfigError, match="2 position"):
        FileReference(str(tmp_path / "pd.csv"), 2)


def test_joints_must_match_the_profile(prof):
    assert check_joints(prof, None) == [0] and check_joints(prof, [3]) == [3]
    with pytest.raises(ConfigError, match="parameters for 1"):
        check_joints(prof, [0, 1])
    with pytest.raises(ConfigError, match="distinct"):
        check_joints(prof, [7])


def test_controller_params_are_the_profiles(prof):
    r = Runner(prof, FakeRobot(), HoldReference())
    assert isinstance(r.controller.params, LimiterParams) and r.controller.variant == prof.variant
