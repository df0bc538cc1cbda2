"""The paper's Fig. 6(c, d) on the twin: a speedJ velocity step with A* = 10 rad/s^2, the dead time between the
command v and the target velocity v_r (getTargetQd), and the slope of v_r's ramp.

The measurement is the one ``admitgym identify`` makes on a real arm, on the same 2 ms samples: row k holds
the state at t_k (the time, v_r and actual velocity read at the start of control period k) and the command
v_k sent after it. At a step edge k (v_k != v_{k-1}, then constant), v_r's samples between 10 % and 90 % of
the step are fitted by a line; its slope is the ramp's (A* when the ramp is the speedJ limit), and the time
t_0 at which the line leaves the level before the edge gives the dead time t_0 - t_k.

Resolution: v_r is sampled every 2 ms and changes once per period, so the measured dead time is the whole
periods of the twin's dead time: exact when the dead time is a multiple of 2 ms (the paper's 6 ms), its
whole-period part otherwise (a 5 ms dead time measures 4 ms). The remaining physics steps shift the PD's
response (and so the actual velocity), not the 2 ms samples of v_r.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: The step of the paper's Fig. 6(c): "the command v was changed from 0 rad/s with A* = 10 rad/s^2".
FIG6_ACCEL = 10.0
FIG6_STEP = 0.2  # rad/s (the paper does not state the final velocity; 0.2 rad/s gives a 20 ms ramp)


@dataclass
class StepResponse:
    """The samples of a speedJ step on one joint and what they show (s, rad/s, rad/s^2)."""

    t: np.ndarray  # state times t_k
    cmd: np.ndarray  # v_k, sent after the state of row k
    target_qd: np.ndarray  # v_r at t_k
    qd: np.ndarray  # actual velocity at t_k
    dead_time: float  # s
    ramp_slope: float  # rad/s^2
    accel: float  # A* of the step
    diverged: bool = False  # MuJoCo's integration blew up (bad-acceleration warning)


def ramp_fit(t: Sequence[float], cmd: Sequence[float], target: Sequence[float], lo: float = 0.1,
             hi: float = 0.9) -> tuple[float, float]:  # fmt: skip
    """(dead time s, ramp slope) at the first step edge of ``cmd`` (see the module docstring); NaNs if the
    samples hold no edge with at least three ramp samples."""
    t, cmd, target = (np.asarray(x, dtype=float) for x in (t, cmd, target))
    edges = np.flatnonzero(np.abs(np.diff(cmd)) > 1e-12) + 1
    for k in edges:
        level, size = target[k], cmd[k] - cmd[k - 1]
        frac = (target[k + 1 :] - level) / size
        end = np.flatnonzero(frac > hi)
        stop = k + 1 + (end[0] if end.size else frac.size)
        sel = np.arange(k + 1, stop)
        sel = sel[(frac[sel - k - 1] >= lo) & (frac[sel - k - 1] <= hi)]
        if sel.size < 3:
            continue
        slope, icpt = np.polyfit(t[sel], target[sel], 1)
        if slope == 0:
            continue
        return float((level - icpt) / slope - t[k]), float(slope)
    return float("nan"), float("nan")


def speedj_step(
    overrides: Mapping[str, Any] | None = None,
    joint: int = 0,
    accel: float = FIG6_ACCEL,
    step: float = FIG6_STEP,
    rest_s: float = 0.02,
    hold_s: float = 0.06,
) -> StepResponse:
    """Fig. 6(c) on the twin built from the default scenario (no pole, no hand) with ``overrides``: v = 0 for
    ``rest_s``, then ``step`` rad/s on ``joint`` for ``hold_s``, speedJ with A* = ``accel``."""
    from admitgym.sim.scenario import make_scenario
    from admitgym.sim.twin import Twin

    sc = make_scenario().with_overrides({**dict(overrides or {}), "world.pole": False, "world.hand.path": "none"})
    twin = Twin(sc)
    n0, n1 = round(rest_s / twin.period), round(hold_s / twin.period)
    cmds = np.r_[np.zeros(n0), np.full(n1, float(step))]
    t, vr, qd = (np.empty(cmds.size) for _ in range(3))
    v6 = np.zeros(6)
    for k, v in enumerate(cmds):
        t[k], vr[k], qd[k] = twin.time, twin.target_qd[joint], twin.qd[joint]
        v6[joint] = v
        twin.tick(v6, accel)
    dead, slope = ramp_fit(t, cmds, vr)
    import mujoco

    diverged = int(twin.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number) > 0
    return StepResponse(t, cmds, vr, qd, dead, slope, float(accel), diverged)
