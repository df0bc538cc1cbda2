"""Stress (slow): dropped and frozen links in a row. The runner never dies by a signal, always exits with its
own status after speedStop was attempted, and its log is intact.

ur_rtde's client can still crash (SIGSEGV) when a speedJ meets the dropped link and reconnects in the caller's
thread while its receive thread reconnects too, and its receive thread can crash on its own after the
runner's stop (about 1 drop in 50 here). That happens in the runner's child process; the supervisor then stops
the arm itself and exits with the fault's status, or 19. Both endings count as stopped."""

from __future__ import annotations

import csv
import os
import subprocess
import sys

import pytest

from admitgym.hardware.emulator.process import EmulatorProcess

PROFILE = "configs/profiles/paper-table1.yaml"
RUNS = int(os.environ.get("ADMITGYM_STRESS_RUNS", "50"))  # at least 50 for the issue; fewer to try it out


def _one(host, fault, log):
    with EmulatorProcess(host, faults=[fault], duration_s=30) as emu:
        argv = [sys.executable, "-m", "admitgym", "run", "--profile", PROFILE, "--robot", host, "--duration", "10",
                "--max-overruns", "200", "--watchdog-hz", "20", "--stall-timeout", "0.05",
                "--log", str(log)]  # fmt: skip
        out = subprocess.run(argv, capture_output=True, text=True, timeout=60)
    return out, emu.events()


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["drop", "freeze"])
def test_links_dropped_and_frozen_in_a_row(tmp_path, kind):
    statuses, crashes = [], []
    for i in range(RUNS):
        log = tmp_path / f"run{i}.csv"
        at = 0.4 + 0.013 * (i % 20)  # the fault lands at a different phase of the cycle each time
        out, ev = _one(f"127.0.60.{1 + i}" if kind == "drop" else f"127.0.61.{1 + i}", f"{kind}@{at:.3f}", log)
        statuses.append(out.returncode)
        assert out.returncode >= 0, f"run {i}: died by signal {-out.returncode}\n{out.stderr[-2000:]}"
        crashed = "ur_rtde client process died by" in out.stderr
        # 6: the link's loss seen; 13: the program seen stopped first (ur_rtde's own reconnect stops and re-uploads
        # it); after a crash, the fault's status if the child had said it, else 19
        assert out.returncode in ((6, 13, 19) if crashed else (6, 13)), f"run {i}: {out.returncode}\n{out.stderr}"
        stop_lines = [ln for ln in out.stdout.splitlines() if ln.startswith(("stop", "supervisor stop"))]
        assert any("speedStop" in ln for ln in stop_lines), f"run {i}: no speedStop attempted\n{out.stdout}"
        if crashed:  # the supervisor's own stop, over fresh sockets
            crashes.append(i)
            assert "supervisor stop: speedStop" in out.stdout, out.stdout
        with open(log) as fh:
            text = fh.read()
        assert text.endswith("\n")
        table = list(csv.DictReader(text.splitlines()))
        # intact: every row whole (how many rows come before the fault at 0.4 s depends on the machine's load)
        assert len(table) > 10 and all(len(r) == len(table[0]) and None not in r.values() for r in table)
        names = [e["event"] for e in ev]
        # the arm stopped: the fresh-socket speedStop reached the program, or the watchdog (or a stop) ended it.
        # (On a loaded machine the stream may stall before the injected fault: then the stop precedes it.)
        started = names.index("program_start")
        assert {"speedStop", "watchdog_expired", "program_end"} & set(names[started:]), names
    assert len(statuses) == RUNS and set(statuses) <= {6, 13, 19}
    print(
        f"{kind}: {RUNS - len(crashes)} ended by the runner alone, {len(crashes)} with the supervisor's stop after "
        f"a crash of the client (runs {crashes})"
    )
