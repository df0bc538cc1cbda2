"""The worker pool: same results as in-process, Ctrl-C stops it at once, and terminate() is bounded."""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from admitgym.workers import WorkerPool, _Deferred


def test_results_match_in_process_in_order_and_unordered():
    xs = [float(i) for i in range(40)]
    want = [math.sqrt(x) for x in xs]
    with WorkerPool(1) as one:
        assert one.map(math.sqrt, xs) == want
    with WorkerPool(2) as two:
        assert two.map(math.sqrt, xs, chunksize=3) == want
        assert sorted(two.imap(math.sqrt, xs, unordered=True)) == sorted(want)
        assert two._pool is not None  # one pool serves both maps
    assert two._pool is None  # closed on a normal end


def test_a_signal_inside_the_deferred_block_is_raised_only_on_leaving_it():
    old = signal.signal(signal.SIGINT, signal.default_int_handler)  # whatever an earlier test left installed
    try:
        reached = False
        with pytest.raises(KeyboardInterrupt):
            with _Deferred():
                signal.raise_signal(signal.SIGINT)
                reached = True  # the block's own code is not cut in the middle
        assert reached
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # the old handler is back
    finally:
        signal.signal(signal.SIGINT, old)


def test_a_deferred_signal_is_dropped_while_already_stopping():
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with _Deferred(reraise=False):
            signal.raise_signal(signal.SIGINT)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, old)


_SCRIPT = textwrap.dedent(
    """
    import sys, time
    from admitgym.workers import WorkerPool
    pool = WorkerPool(2)
    try:
        with pool:
            print("started", flush=True)
            pool.map(time.sleep, [30.0] * 6)
    except KeyboardInterrupt:
        print("interrupted", flush=True)
        sys.exit(130)
    """
)


def test_ctrl_c_to_the_process_group_stops_the_map_and_its_workers_at_once():
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([os.getcwd(), os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen(
        [sys.executable, "-c", _SCRIPT], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, env=env, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    assert proc.stdout.readline().strip() == "started"
    time.sleep(3.0)  # the workers are up and inside time.sleep(30)
    os.killpg(proc.pid, signal.SIGINT)
    t0 = time.perf_counter()
    try:
        out, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        pytest.fail("Ctrl-C did not stop the pool within 20 s")
    assert proc.returncode == 130, err
    assert "interrupted" in out
    assert time.perf_counter() - t0 < 15.0  # not the 30 s of the tasks
    deadline = time.monotonic() + 5.0
    while (left := _workers_of(proc.pid)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert left == [], f"workers left running: {left}"


def _workers_of(pgid: int) -> list[str]:
    """The pool workers still running in a process group."""
    out = subprocess.run(["pgrep", "-g", str(pgid), "-f", "spawn_main"], capture_output=True, text=True).stdout
    return out.split()


_STUCK = textwrap.dedent(
    """
    import math, time
    import admitgym.workers as workers
    workers.TERMINATE_S = 1.0
    pool = workers.WorkerPool(2)
    assert pool.map(math.sqrt, [1.0, 4.0]) == [1.0, 2.0]
    inner = pool._pool
    procs = list(inner._pool)
    inner.terminate = lambda: time.sleep(3600)  # the pool's own shutdown is stuck (a handler thread's lock)
    t0 = time.perf_counter()
    pool.terminate()
    print("returned", round(time.perf_counter() - t0, 2), flush=True)
    time.sleep(1.0)  # long enough for a worker to be respawned, if the pool still did
    print("alive", sum(p.is_alive() for p in inner._pool), flush=True)
    """
)


def test_terminate_is_bounded_and_the_process_exits_when_the_pools_own_shutdown_hangs():
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([os.getcwd(), os.environ.get("PYTHONPATH", "")])}
    try:
        out = subprocess.run([sys.executable, "-c", _STUCK], capture_output=True, text=True, timeout=30, env=env)
    except subprocess.TimeoutExpired:
        pytest.fail("the process did not exit: the abandoned pool's finalizer waited on its stuck locks")
    assert out.returncode == 0, out.stderr
    lines = dict(line.split() for line in out.stdout.splitlines())
    assert float(lines["returned"]) < 5.0  # bounded by TERMINATE_S, not the hour
    assert lines["alive"] == "0"  # killed, and none respawned


def test_a_map_left_early_is_not_waited_for_on_close():
    pool = WorkerPool(2)
    t0 = time.perf_counter()
    for _ in pool.imap(time.sleep, [0.0] + [5.0] * 6):
        break  # the consumer stops after the first result; 6 x 5 s are queued or running
    pool.close()
    assert time.perf_counter() - t0 < 4.0  # terminated, not joined after 15 s of work
    assert pool._pool is None


def test_the_previous_handler_gets_the_deferred_signal():
    seen = []
    old = signal.signal(signal.SIGINT, lambda s, f: seen.append(s))
    try:
        with _Deferred():
            signal.raise_signal(signal.SIGINT)
            assert seen == []  # deferred inside the block
        assert seen == [signal.SIGINT]  # then the custom handler, not a KeyboardInterrupt
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        with _Deferred():
            signal.raise_signal(signal.SIGINT)  # an ignored Ctrl-C stays ignored
    finally:
        signal.signal(signal.SIGINT, old)


def test_a_deferred_sigterm_is_delivered_even_when_the_block_raises():
    seen = []
    old = signal.signal(signal.SIGTERM, lambda s, f: seen.append(s))
    try:
        with pytest.raises(ValueError), _Deferred():
            signal.raise_signal(signal.SIGTERM)
            raise ValueError("the block fails")
        with _Deferred(reraise=False):
            signal.raise_signal(signal.SIGTERM)
        assert seen == [signal.SIGTERM, signal.SIGTERM]
    finally:
        signal.signal(signal.SIGTERM, old)
