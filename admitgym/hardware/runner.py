"""The 500 Hz runner: eq. (38), one step of eq. (28), speedJ; fail-safe on every fault.

Each cycle (``initPeriod`` / ``waitPeriod``): read ``getActualQ``, ``getActualCurrent``, the timestamp and the
safety bits; check them; estimate f (eq. 38) for the controlled joints; step the same
:class:`~admitgym.control.AdmittanceController` as everywhere; clip v_k to the profile's V; ``speedJ`` with
zero for the other joints; write a log row. On a fault (see :data:`FAULTS`), SIGINT or SIGTERM: a one-line
message, ``speedStop``, ``stopScript``, disconnect, the log flushed, a non-zero exit status.
"""

from __future__ import annotations

import bisect
import csv
import gc
import math
import signal
import time
from array import array
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

from admitgym.control import AdmittanceController
from admitgym.errors import ConfigError
from admitgym.hardware.estimate import ForceEstimator
from admitgym.hardware.log import CycleLog
from admitgym.hardware.robot import SAFETY_ESTOP_BITS, SAFETY_PROTECTIVE_BIT, URRobot

PERIOD_S = 0.002
STALE_CYCLES = 50  # 100 ms without a new robot timestamp: the state stream has stalled
OVERRUN_WINDOW = 500  # cycles (1 s) over which overruns are counted against the profile's bound

#: What ends a run, with its exit status.
FAULTS = {
    "completed": 0,
    "non_finite": 3,
    "protective_stop": 4,
    "emergency_stop": 5,
    "connection_lost": 6,
    "overruns": 7,
    "joint_limit": 8,
    "speedj_refused": 9,
    "controller": 10,
    "sigint": 130,
    "sigterm": 143,
}


class HoldReference:
    """p_d held at the start position (``--hold``)."""

    def __init__(self) -> None:
        self.pd: list[float] | None = None

    def start(self, q0: Sequence[float]) -> None:
        self.pd = list(q0)

    def __call__(self, t: float) -> list[float]:
        return self.pd


class FileReference:
    """p_d from a CSV with a header: ``time`` (s from the start) and one column per controlled joint (rad),
    linearly interpolated, held after the last row."""

    def __init__(self, path: str, n_joints: int) -> None:
        try:
            with open(path, encoding="utf-8") as fh:
                rows = [r for r in csv.reader(fh) if r and not r[0].startswith("#")]
            body = [[float(x) for x in r] for r in rows[1:]]
        except (OSError, ValueError, IndexError) as exc:
            raise ConfigError(f"--pd {path}: cannot read a CSV of numbers with a header row ({exc})") from None
        if not body or any(len(r) != n_joints + 1 for r in body):
            raise ConfigError(f"--pd {path}: every row needs time and {n_joints} position(s)")
        self.t = [r[0] for r in body]
        if any(b <= a for a, b in zip(self.t, self.t[1:])) or not all(math.isfinite(x) for r in body for x in r):
            raise ConfigError(f"--pd {path}: times must increase and every value be finite")
        self.rows = [r[1:] for r in body]

    def start(self, q0: Sequence[float]) -> None:
        pass

    def __call__(self, t: float) -> list[float]:
        i = bisect.bisect_right(self.t, t)
        if i == 0:
            return self.rows[0]
        if i >= len(self.t):
            return self.rows[-1]
        t0, t1 = self.t[i - 1], self.t[i]
        w = (t - t0) / (t1 - t0)
        return [a + w * (b - a) for a, b in zip(self.rows[i - 1], self.rows[i])]


@dataclass
class RunResult:
    """How a run ended and what it measured."""

    reason: str = "completed"
    message: str = ""
    cycles: int = 0
    overruns: int = 0
    work_us: array = field(default_factory=lambda: array("d"))  # the runner's own work per cycle
    busy_us: array = field(default_factory=lambda: array("d"))  # work plus the ur_rtde calls, per cycle
    # running sums of -k_t c + f_g (before the dead zone) per controlled joint, for its std (Welford)
    torque_n: int = 0
    torque_mean: list[float] = field(default_factory=list)
    torque_m2: list[float] = field(default_factory=list)
    stop_s: float = 0.0
    stop_times: dict = field(default_factory=dict)
    stream_alive: bool = True
    fault_t: float = 0.0
    max_abs_v_cmd: float = 0.0

    @property
    def exit_status(self) -> int:
        return FAULTS[self.reason]

    def torque_std(self) -> list[float]:
        """Population std of the torque estimate (before the dead zone) per controlled joint, Nm."""
        if self.torque_n < 2:
            return [float("nan")] * len(self.torque_mean)
        return [math.sqrt(m2 / self.torque_n) for m2 in self.torque_m2]

    def summary(self, joints: Sequence[int]) -> str:
        def pct(xs: list[float], p: float) -> float:
            if not xs:
                return float("nan")
            s = sorted(xs)
            return s[min(len(s) - 1, math.ceil(p / 100 * len(s)) - 1)]

        stds = [f"j{j} {s:.3f}" for j, s in zip(joints, self.torque_std())]
        lines = [
            f"run: {self.reason}" + (f" ({self.message})" if self.message else ""),
            f"cycles {self.cycles}, overruns {self.overruns}, max |v_cmd| {self.max_abs_v_cmd:.4f} rad/s",
            "stop: "
            + (
                ", ".join(f"{k} {v * 1e3:.0f} ms" for k, v in self.stop_times.items())
                if self.stream_alive
                else "state stream dead: no blocking ur_rtde call, process exit closes the sockets"
            ),
            f"torque estimate std (Nm, before the dead zone): {', '.join(stds)}",
            f"runner work per cycle (us): p50 {pct(self.work_us, 50):.1f}, p99.9 {pct(self.work_us, 99.9):.1f}, "
            f"max {max(self.work_us, default=float('nan')):.1f} "
            f"({pct(self.work_us, 99.9) / (PERIOD_S * 1e6) * 100:.2f} % of the 2 ms cycle at p99.9); "
            f"with the ur_rtde calls p99.9 {pct(self.busy_us, 99.9):.1f}",
        ]
        return "\n".join(lines)


class Runner:
    """Profile + controller + a robot at 500 Hz. ``robot`` needs URRobot's attributes (tests may fake it)."""

    def __init__(
        self,
        profile,
        robot: URRobot,
        reference: HoldReference | FileReference | Callable,
        duration_s: float | None = None,
        log: CycleLog | None = None,
        max_overruns: int | None = None,
        watchdog_hz: float = 20.0,
        joints: Sequence[int] | None = None,
        on_fault: Callable[[str, str], None] | None = None,
        max_cycles: int | None = None,
        stall_s: float = STALE_CYCLES * PERIOD_S,
    ) -> None:
        self.profile = profile
        self.robot = robot
        self.reference = reference
        self.duration_s = duration_s
        self.joints = list(joints if joints is not None else profile.joints)
        self.log = log or CycleLog(None, self.joints)
        self.max_overruns = int(profile.max_overruns if max_overruns is None else max_overruns)
        self.watchdog_hz = float(watchdog_hz)
        n = len(self.joints)
        self.controller = AdmittanceController(profile.params, profile.variant, n)
        self.estimator = ForceEstimator(profile.torque_constants, self.joints, profile.dead_zone)
        arr = profile.params.arrays(n)
        self.v_max = [float(x) for x in arr["V"]]
        self.accel = float(profile.speedj_acceleration)
        self.limits = [tuple(map(float, lim)) for lim in profile.joint_limits]
        self._signal: str | None = None
        self.on_fault = on_fault
        self.max_cycles = max_cycles
        self.stale_cycles = max(2, round(stall_s / PERIOD_S))

    def _on_signal(self, signum, frame) -> None:
        self._signal = "sigint" if signum == signal.SIGINT else "sigterm"

    def run(self) -> RunResult:
        res = RunResult()
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        stream_alive = True
        # no garbage collector pauses inside the 2 ms loop: the loop makes no reference cycles
        gc_was_enabled = gc.isenabled()
        gc.collect()
        gc.freeze()
        gc.disable()
        try:
            stream_alive = self._loop(res)
        finally:
            if gc_was_enabled:
                gc.enable()
            gc.unfreeze()
            t0 = time.monotonic()
            res.stop_times = self.robot.stop(stream_alive=stream_alive)
            res.stop_s = time.monotonic() - t0
            res.stream_alive = stream_alive
            self.log.close()
            for s, h in old.items():
                signal.signal(s, h)
        return res

    def _fault(self, res: RunResult, reason: str, message: str) -> None:
        res.reason, res.message = reason, message
        res.fault_t = time.monotonic()
        if self.on_fault is not None:
            self.on_fault(reason, message)  # said at once, before the (possibly slow) stop sequence

    def _loop(self, res: RunResult) -> bool:
        """The cycles; returns whether the state stream is still alive (the stop may then block on it)."""
        rb, joints, est, ctrl, log = self.robot, self.joints, self.estimator, self.controller, self.log
        n = len(joints)
        perf = time.perf_counter
        q = list(rb.actual_q())
        if not all(math.isfinite(x) for x in q):
            self._fault(res, "non_finite", f"non-finite joint angles at start: {q}")
            return True
        self.reference.start([q[j] for j in joints])
        ctrl.reset([q[j] for j in joints], self.reference(0.0))
        if self.watchdog_hz > 0 and not rb.set_watchdog(self.watchdog_hz):
            self._fault(res, "speedj_refused", "the robot refused setWatchdog (is the control script running?)")
            return True
        v6 = [0.0] * 6
        v_max, accel, limits = self.v_max, self.accel, self.limits
        overruns: deque[int] = deque()
        last_ts, stale = None, 0
        t_start = time.monotonic()
        prev_start = None
        k = 0
        res.torque_mean, res.torque_m2 = [0.0] * n, [0.0] * n
        t_mean, t_m2 = res.torque_mean, res.torque_m2
        while True:
            t_cycle = rb.init_period()
            c0 = perf()
            if self._signal:
                self._fault(res, self._signal, f"stopped by {self._signal.upper()}")
                return True
            t = time.monotonic() - t_start
            if (self.duration_s is not None and t >= self.duration_s) or k == self.max_cycles:
                return True
            try:
                q = rb.actual_q()
                cur = rb.actual_current()
                ts = rb.timestamp()
                bits = rb.safety_bits()
            except RuntimeError as exc:
                self._fault(res, "connection_lost", f"reading the robot state failed: {exc}")
                return False
            w0 = perf()
            if bits & SAFETY_ESTOP_BITS:
                self._fault(res, "emergency_stop", f"the robot reports an emergency stop (safety bits {bits:#x})")
                return True
            if bits & SAFETY_PROTECTIVE_BIT:
                self._fault(res, "protective_stop", f"the robot reports a protective stop (safety bits {bits:#x})")
                return True
            if len(q) != 6 or len(cur) != 6 or not all(math.isfinite(x) for x in (*q, *cur, ts)):
                self._fault(res, "non_finite", f"non-finite reading: q={list(q)}, current={list(cur)}, t={ts}")
                return True
            if ts == last_ts:
                stale += 1
                if stale >= self.stale_cycles:
                    ms = stale * PERIOD_S * 1e3
                    self._fault(res, "connection_lost", f"no new robot state for {ms:.0f} ms (stream stalled or lost)")
                    return False
            else:
                last_ts, stale = ts, 0
            for j in range(6):
                lo, hi = limits[j]
                if not lo <= q[j] <= hi:
                    self._fault(res, "joint_limit", f"joint {j} at {q[j]:.4f} rad is outside [{lo:.4f}, {hi:.4f}]")
                    return True
            f = est(q, cur)
            pd = self.reference(t)
            try:
                qk = ctrl.step(f, pd).tolist()
            except ValueError as exc:
                self._fault(res, "controller", f"controller step refused its input: {exc}")
                return True
            vk = ctrl.velocity.tolist()
            for i in range(n):
                j = joints[i]
                lo, hi = limits[j]
                if not lo <= qk[i] <= hi:
                    self._fault(
                        res, "joint_limit", f"commanded joint {j} at {qk[i]:.4f} rad leaves [{lo:.4f}, {hi:.4f}]"
                    )
                    return True
                v = vk[i]
                vm = v_max[i]
                v6[j] = vm if v > vm else (-vm if v < -vm else v)
            work_a = perf() - w0
            try:
                ok = rb.speed_j(v6, accel, PERIOD_S)
            except RuntimeError as exc:
                self._fault(res, "connection_lost", f"speedJ failed: {exc}")
                return False
            w1 = perf()
            if not ok:
                # the control stream may have seen a safety stop before the state stream: wait up to 20 ms to
                # say which (the arm is not being driven: the program no longer takes commands)
                bits = 0
                for _ in range(10):
                    try:
                        bits = rb.safety_bits()
                    except RuntimeError:
                        break
                    if bits & (SAFETY_ESTOP_BITS | SAFETY_PROTECTIVE_BIT):
                        break
                    time.sleep(PERIOD_S)
                if bits & SAFETY_ESTOP_BITS:
                    self._fault(res, "emergency_stop", f"the robot reports an emergency stop (safety bits {bits:#x})")
                elif bits & SAFETY_PROTECTIVE_BIT:
                    self._fault(res, "protective_stop", f"the robot reports a protective stop (safety bits {bits:#x})")
                else:
                    try:
                        alive = rb.connected()
                    except RuntimeError:
                        alive = False
                    if not alive:  # a dropped connection also makes speedJ return False: say which it was
                        self._fault(res, "connection_lost", "speedJ failed: the connection to the robot was lost")
                        return False
                    self._fault(res, "speedj_refused", "the robot refused speedJ (control script not running)")
                return True
            # overrun: the cycle's work outlasted the period, or the loop was late to start it
            over = (w1 - c0) > PERIOD_S or (prev_start is not None and c0 - prev_start > 1.5 * PERIOD_S)
            prev_start = c0
            if over:
                res.overruns += 1
                overruns.append(k)
                while overruns and overruns[0] <= k - OVERRUN_WINDOW:
                    overruns.popleft()
                if len(overruns) > self.max_overruns:
                    window = OVERRUN_WINDOW * PERIOD_S
                    msg = f"{len(overruns)} cycle overruns within {window:g} s (bound {self.max_overruns})"
                    self._fault(res, "overruns", msg)
                    return True
            amax = max(abs(x) for x in v6)
            if amax > res.max_abs_v_cmd:
                res.max_abs_v_cmd = amax
            res.torque_n += 1
            inv = 1.0 / res.torque_n
            for i, r in enumerate(est.raw):
                d = r - t_mean[i]
                t_mean[i] += d * inv
                t_m2[i] += d * (r - t_mean[i])
            a_k = ctrl.acceleration.tolist()
            j_k = ctrl.jerk.tolist()
            work_us = (perf() - w1 + work_a) * 1e6
            log.write([k, t, ts, *q, *cur, *f, *pd, *qk, *vk, *a_k, *j_k, *(v6[j] for j in joints), work_us,
                       int(over)])  # fmt: skip
            res.work_us.append(work_us)
            res.busy_us.append((perf() - c0) * 1e6)
            res.cycles = k = k + 1
            rb.wait_period(t_cycle)


def check_joints(profile, joints: Sequence[int] | None) -> list[int]:
    """The controlled joints: the profile's, or ``--joints`` when it names as many distinct joints 0..5."""
    if joints is None:
        return list(profile.joints)
    js = list(joints)
    if len(set(js)) != len(js) or not all(0 <= j <= 5 for j in js):
        raise ConfigError(f"--joints {js}: distinct robot joints 0..5 expected")
    if len(js) != len(profile.joints):
        raise ConfigError(
            f"--joints {js}: the profile has parameters for {len(profile.joints)} joint(s) {list(profile.joints)}"
        )
    return js
