"""The runner's CSV log: its columns, in order, and every row on disk as soon as it is written."""

import csv
import math

from admitgym.hardware.log import CycleLog, header

PER_JOINT = ("f", "pd", "q_k", "v_k", "a_k", "j_k", "v_cmd", "set")


def test_one_joint_header_in_full():
    assert header([0]) == [
        "cycle", "time_s", "robot_time_s",
        "q0", "q1", "q2", "q3", "q4", "q5",
        "current0", "current1", "current2", "current3", "current4", "current5",
        "f0", "pd0", "q_k0", "v_k0", "a_k0", "j_k0", "v_cmd0", "set0",
        "work_us", "overrun", "stale", "safety_bits",
    ]  # fmt: skip


def test_the_controlled_joints_are_named_by_their_robot_index_and_grouped_by_signal():
    cols = header([2, 5])
    assert len(cols) == 3 + 12 + 2 * len(PER_JOINT) + 4 and len(set(cols)) == len(cols)
    per_joint = cols[15:-4]
    assert per_joint == [f"{name}{j}" for name in PER_JOINT for j in (2, 5)]
    assert cols[3:9] == [f"q{i}" for i in range(6)]  # all six joints, whichever are controlled
    assert "f0" not in cols and "f1" not in cols


def test_every_row_is_on_disk_before_close_and_floats_read_back_exactly(tmp_path):
    path = tmp_path / "log.csv"
    cols = header([1])
    log = CycleLog(str(path), [1])
    assert path.read_text() == ",".join(cols) + "\n"  # the header, flushed at once
    rows = [[k, 0.1 + 0.2 * k, 1e-300, -0.0, *[math.pi / 7] * (len(cols) - 4)] for k in (-1, 0, 1)]
    for i, row in enumerate(rows):
        log.write(row)
        assert log.rows == i + 1
        lines = path.read_text().splitlines()
        assert len(lines) == i + 2  # readable while the run goes on
    got = list(csv.reader(path.open()))
    assert got[0] == cols
    assert [[float(x) for x in r] for r in got[1:]] == [[float(x) for x in r] for r in rows]
    assert math.copysign(1.0, float(got[1][3])) == -1.0  # -0.0 keeps its sign
    log.close()
    log.close()  # twice is harmless
    assert path.read_text().count("\n") == 4


def test_no_path_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    log = CycleLog(None, [0])
    log.write([1.0, 2.0])
    log.close()
    assert log.rows == 0 and list(tmp_path.iterdir()) == []


def test_a_new_log_replaces_an_old_file(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("old,contents\n1,2\n")
    CycleLog(str(path), [0]).close()
    assert path.read_text().splitlines() == [",".join(header([0]))]
