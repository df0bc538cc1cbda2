"""The preliminary experiment of the paper's Fig. 6: a speedJ step and a sine on one joint with a given A*;
the dead time and the servo bandwidth estimated from target (v_r, getTargetQd) and actual joint velocities.

The dead time is measured on the controller's clock (``getTimestamp``): each step edge is sent right after a
state with timestamp t_c; the ramp of v_r that follows (slope A*) is fitted by a line and extrapolated back to
the level before the edge, at t_0; the dead time is t_0 - t_c, the smallest over the edges (a late cycle on
the computer's side only adds delay). The servo bandwidth is
the bandwidth of the twin's servo model (a PD on the target position with velocity feed-forward, damping
ratio 0.7) that best explains the actual velocity from v_r (a grid search).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

PERIOD_S = 0.002
MAX_DEAD_TIME_S = 0.1  # s: no UR servo answers later than this; a longer estimate is a disturbed ramp


@dataclass
class Record:
    """Per cycle: the controller time, the command sent after that state, v_r and the actual velocity."""

    t: list[float] = field(default_factory=list)
    cmd: list[float] = field(default_factory=list)
    target: list[float] = field(default_factory=list)
    actual: list[float] = field(default_factory=list)


def command_profile(step_v: float, sine_amp: float, sine_hz: float, sine_cycles: int = 2) -> list[float]:
    """The velocity sent each cycle: rest, step up, rest, step down, rest, sine, rest (rad/s)."""
    n = lambda s: round(s / PERIOD_S)  # noqa: E731
    seq = [0.0] * n(0.2) + [step_v] * n(0.5) + [0.0] * n(0.5) + [-step_v] * n(0.5) + [0.0] * n(0.5)
    seq += [sine_amp * math.sin(2 * math.pi * sine_hz * k * PERIOD_S) for k in range(n(sine_cycles / sine_hz))]
    return seq + [0.0] * n(0.3)


def record(robot, joint: int, commands: Sequence[float], accel: float) -> Record:
    """Send ``commands`` on ``joint`` one per 2 ms cycle and record what the controller reports."""
    rec = Record()
    v6 = [0.0] * 6
    for v in commands:
        t_cycle = robot.init_period()
        rec.t.append(robot.timestamp())
        rec.target.append(robot.target_qd()[joint])
        rec.actual.append(robot.actual_qd()[joint])
        v6[joint] = v
        rec.cmd.append(v)
        if not robot.speed_j(v6, accel, PERIOD_S):
            raise RuntimeError("the robot refused speedJ during identification")
        robot.wait_period(t_cycle)
    # the states after the last command
    for _ in range(3):
        time.sleep(PERIOD_S)
    return rec


def _fit_line(xs: Sequence[float], ys: Sequence[float]) -> tuple[float, float]:
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return slope, my - slope * mx


def dead_times(rec: Record, lo: float = 0.1, hi: float = 0.9) -> list[float]:
    """One dead-time estimate (s) per step edge of the command (see the module docstring)."""
    out = []
    for k in range(1, len(rec.cmd)):
        before, after = rec.cmd[k - 1], rec.cmd[k]
        if before == after or abs(after - before) < 1e-9:
            continue
        # a step edge: the next command stays equal for a while
        if any(rec.cmd[m] != after for m in range(k, min(k + 25, len(rec.cmd)))):
            continue
        # and the one before it held for a while: an edge just after a zero sent for a stale sample is skipped
        if any(rec.cmd[m] != before for m in range(max(0, k - 10), k)):
            continue
        level, size = rec.target[k], after - before
        xs, ys = [], []
        for m in range(k + 1, min(k + 250, len(rec.t))):
            frac = (rec.target[m] - level) / size
            if lo <= frac <= hi:
                xs.append(rec.t[m])
                ys.append(rec.target[m])
            if frac > hi:
                break
        # one sample per controller time (the client may read the same state twice)
        pts = dict(zip(xs, ys))
        if len(pts) < 3:
            continue
        slope, icpt = _fit_line(list(pts), list(pts.values()))
        if slope == 0:
            continue
        t0 = (level - icpt) / slope
        d = t0 - rec.t[k]
        # a ramp disturbed by a zero-velocity command (the runner's answer to a stale sample) can fit a line
        # anywhere: only a delay in [0, MAX_DEAD_TIME_S] is physical
        if -1e-9 <= d <= MAX_DEAD_TIME_S:  # (rounding may make an exact zero slightly negative)
            out.append(d)
    return out


def servo_bandwidth(rec: Record, damping_ratio: float = 0.7, substeps: int = 4) -> tuple[float, float]:
    """The servo bandwidth (Hz) that best explains the actual velocity from v_r, and the RMS error (rad/s).

    The servo model is the twin's: a PD on the target position q_r (v_r integrated) with velocity feed-forward,
    a = w^2 (q_r - q) + 2 zeta w (v_r - qd), w = 2 pi bandwidth, integrated over ``substeps`` per 2 ms cycle.
    With the feed-forward, a ramp of v_r is followed exactly; the corners of the ramps carry the information.
    """
    import numpy as np

    pts: dict[float, tuple[float, float]] = {}
    for t, x, y in zip(rec.t, rec.target, rec.actual):
        pts[t] = (x, y)
    ts = sorted(pts)
    vr = np.array([pts[t][0] for t in ts])
    qd_meas = np.array([pts[t][1] for t in ts])
    bws = 0.5 * 1.04 ** np.arange(156)  # 0.5 Hz .. about 230 Hz (the explicit substeps stay stable below that)
    w = 2 * np.pi * bws
    kp, kv = w * w, 2 * damping_ratio * w
    h = PERIOD_S / substeps
    q = np.zeros_like(w)
    qd = np.full_like(w, qd_meas[0])
    q_r = 0.0
    err = np.zeros_like(w)
    for k in range(1, len(vr)):
        # the state of sample k reflects v_r_k applied over the cycle that ended at it
        steps = max(1, round((ts[k] - ts[k - 1]) / PERIOD_S))
        for _ in range(steps):
            q_r += vr[k] * PERIOD_S
            for _ in range(substeps):
                a = kp * (q_r - q) + kv * (vr[k] - qd)
                qd = qd + a * h
                q = q + qd * h
        err += (qd - qd_meas[k]) ** 2
    err[~np.isfinite(err)] = np.inf
    i = int(np.argmin(err))
    return float(bws[i]), float(np.sqrt(err[i] / max(1, len(vr) - 1)))


def identify(robot, joint: int, accel: float = 5.0, step_v: float = 0.1, sine_amp: float = 0.1,
             sine_hz: float = 1.0) -> dict:  # fmt: skip
    """Run the experiment on ``robot`` (a :class:`~admitgym.hardware.robot.URRobot`) and return the estimates."""
    rec = record(robot, joint, command_profile(step_v, sine_amp, sine_hz), accel)
    return estimate(rec, accel)


def estimate(rec: Record, accel: float) -> dict:
    """The dead time (s) and servo bandwidth (Hz) from a record of the experiment (see :func:`identify`)."""
    dts = dead_times(rec)
    if not dts:
        raise RuntimeError("no step edge produced a usable v_r ramp (is the joint moving?)")
    # a late cycle on the computer's side only ever adds delay to an edge: the smallest is the servo's own
    dt = min(dts)
    bw, rms = servo_bandwidth(rec)
    return {
        "dead_time": dt,
        "dead_time_cycles": dt / PERIOD_S,
        "dead_time_edges": dts,
        "bandwidth_hz": bw,
        "bandwidth_fit_rms": rms,
        "accel": accel,
        "samples": len(rec.t),
    }


def calibration_yaml(result: dict, joint: int, robot: str) -> str:
    """The twin calibration file: ``servo`` keys as in a scenario, plus how they were measured."""
    import yaml

    data = {
        "schema_version": 1,
        "kind": "twin-calibration",
        "servo": {
            "dead_time": round(float(result["dead_time"]), 6),
            "bandwidth_hz": round(float(result["bandwidth_hz"]), 3),
            "accel_limit": float(result["accel"]),
        },
        "identification": {
            "robot": robot,
            "joint": joint,
            "dead_time_edges_s": [round(float(x), 6) for x in result["dead_time_edges"]],
            "bandwidth_fit_rms": round(float(result["bandwidth_fit_rms"]), 6),
            "samples": int(result["samples"]),
            "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        },
    }
    head = "# admitgym twin calibration from `admitgym identify` (paper Fig. 6); use with --calibration\n"
    return head + yaml.safe_dump(data, sort_keys=False)
