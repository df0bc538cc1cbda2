"""The supervisor around the ur_rtde client: a child's own status passed through, a child that dies without
finishing its stop answered by the supervisor's stop (never the robot's real ports here: the stop is
recorded), the log's torn last row mended, and the reporter's lines."""

import os
import signal

import pytest

from admitgym.hardware import supervise as sv
from admitgym.hardware.runner import FAULTS
from admitgym.hardware.supervise import HEARTBEAT_S, Reporter, mend_log

HOST = "192.0.2.1"  # TEST-NET-1: never contacted, the stop is recorded instead


@pytest.fixture
def stops(monkeypatch):
    """The supervisor's independent stops, recorded; each answers the next outcome of ``stops.outcomes``."""

    class Stops(list):
        def __init__(self):
            super().__init__()
            self.outcomes = [("sent", "Stopped")]

    calls = Stops()

    def fake(host, deceleration=10.0, timeout_s=0.5, report=None):
        speed, dash = calls.outcomes[min(len(calls), len(calls.outcomes) - 1)]
        calls.append(host)
        return {"speedStop": (0.001, speed), "dashboard stop": (0.002, dash)}

    monkeypatch.setattr(sv, "independent_stop", fake)
    return calls


def test_a_child_that_finishes_returns_its_own_status_and_no_stop_is_sent(stops):
    def child(rep):
        rep("stop speedStop")  # its own stop, reported before it acts
        return FAULTS["tracking_error"]

    assert sv.supervise(child, HOST) == FAULTS["tracking_error"]
    assert sv.supervise(lambda rep: 0, HOST) == 0
    assert stops == []


def test_a_child_that_raises_exits_with_the_internal_error_status(stops, capfd):
    def child(rep):
        raise RuntimeError("boom")

    assert sv.supervise(child, HOST) == FAULTS["internal_error"]
    assert "internal error: RuntimeError: boom" in capfd.readouterr().err and stops == []


def test_a_child_killed_mid_run_is_answered_by_the_supervisors_stop(stops, capfd, tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("cycle,time_s\n0,0.0\n1,0.00")  # the child died mid-row

    def child(rep):
        rep("stop speedStop")
        os.kill(os.getpid(), signal.SIGKILL)

    assert sv.supervise(child, HOST, str(log)) == FAULTS["client_crashed"]
    out, err = capfd.readouterr()
    assert stops == [HOST]
    assert "died by SIGKILL (stop steps tried: speedStop)" in err
    assert "supervisor stop: speedStop sent 1 ms, dashboard stop Stopped 2 ms" in out
    assert log.read_text() == "cycle,time_s\n0,0.0\n"


def test_the_fault_the_child_reported_is_the_exit_status(stops):
    def child(rep):
        rep("fault protective_stop")
        os._exit(0)  # gone before its "exit" line: it never finished its stop

    assert sv.supervise(child, HOST) == FAULTS["protective_stop"] and stops == [HOST]


def test_a_register_in_use_is_retried_and_a_failed_stop_is_shouted(stops, capfd):
    stops.outcomes = [("refused (IN_USE)", "Stopped"), ("sent", "Stopped")]
    assert sv.supervise(lambda rep: os._exit(1), HOST) == FAULTS["client_crashed"]
    assert stops == [HOST, HOST]  # once more after the dead client's sockets closed
    assert "exited with status 1 before finishing its stop" in capfd.readouterr().err

    stops.clear()
    stops.outcomes = [("timeout", "failed (Connection refused)")]
    sv.supervise(lambda rep: os._exit(1), HOST)
    assert len(stops) == 1  # a timeout is not retried
    assert "THE SUPERVISOR'S speedStop FAILED (timeout); dashboard stop: failed (Connection refused)" in (
        capfd.readouterr().out
    )


@pytest.mark.parametrize(
    ("text", "mended"),
    [("a,b\n1,2\n3,", "a,b\n1,2\n"), ("a,b\n1,2\n", "a,b\n1,2\n"), ("a,b", ""), ("", "")],
)
def test_mend_log_keeps_whole_rows_only(tmp_path, text, mended):
    path = tmp_path / "log.csv"
    path.write_text(text)
    mend_log(str(path))
    assert path.read_text() == mended


def test_mend_log_without_a_log_does_nothing(tmp_path):
    mend_log(None)
    mend_log(str(tmp_path / "missing.csv"))
    assert list(tmp_path.iterdir()) == []


def test_the_reporter_writes_one_bounded_line_per_event_and_beats_once_per_period(monkeypatch):
    clock = iter([100.0, 100.0 + HEARTBEAT_S / 2, 100.0 + HEARTBEAT_S])
    monkeypatch.setattr(sv.time, "monotonic", lambda: next(clock))
    r, w = os.pipe()
    try:
        rep = Reporter(w)
        rep("fault a\nb")
        rep("x" * 1000)
        assert [rep.parent_gone() for _ in range(3)] == [None] * 3  # no parent given: never gone
        data = os.read(r, 8192).decode()
        assert data == "fault a b\n" + "x" * 400 + "\n" + "beat\n" * 2  # at 0 and at HEARTBEAT_S, not between
        os.close(r)
        rep("nobody reads")  # a broken pipe is not an error in the child
    finally:
        os.close(w)
