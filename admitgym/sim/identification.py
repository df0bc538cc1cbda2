"""Measurements of the twin's physics against the laws it claims, the way one would measure the real arm.

- :func:`lockin`: the complex amplitude of a sinusoid of known frequency in a sampled signal (least squares
  on cos, sin, offset and drift).
- :func:`interface_impedance`: what the end effector feels at the pole or in the hand: joint 0 dithered by
  speedJ at each frequency around a pressed (or held) pose, the normal force over the end effector's normal
  displacement, Z(w) in N/m (complex: k + i w c - w^2 m for a spring-damper-mass).
- :func:`velocity_bandwidth`: the servo's -3 dB bandwidth: the frequency at which the response of actual_qd
  to a small sinusoidal speedJ command (free space, A* not limiting) falls to 1/sqrt(2) of its low-frequency
  value. This is the bandwidth in its usual sense, unlike the PD's natural frequency ``servo.pd_frequency_hz``.
- :func:`velocity_step`: the response to a speedJ step (Fig. 6(c, d)): the dead time between the command and
  target_qd, and the ramp slope.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np

from admitgym.sim.scenario import Scenario, load_scenario
from admitgym.sim.twin import Twin

T = 0.002


def lockin(x: np.ndarray, t: np.ndarray, freq_hz: float) -> complex:
    """Complex amplitude X of x(t) ~ Re(X e^{i w t}) + offset + drift t (least squares)."""
    w = 2.0 * math.pi * freq_hz
    A = np.column_stack([np.cos(w * t), -np.sin(w * t), np.ones_like(t), t - t.mean()])
    coef, *_ = np.linalg.lstsq(A, np.asarray(x, dtype=float), rcond=None)
    return complex(coef[0], coef[1])


def _normal_force(twin: Twin) -> float:
    m, d = twin.model, twin.data
    f6 = np.zeros(6)
    total = 0.0
    for i in range(d.ncon):
        mujoco.mj_contactForce(m, d, i, f6)
        total += f6[0]
    return total


def interface_impedance(
    scenario: Scenario | str,
    freqs_hz: Sequence[float],
    *,
    where: str = "pole",
    amplitude_m: float = 2e-4,
    preload_n: float = 20.0,
    cycles: int = 6,
) -> np.ndarray:
    """Z(w) = normal force / normal displacement (N/m, complex) felt by the end effector, per frequency.

    ``where="pole"``: the twin of ``scenario`` (it must have the pole) is driven into the pole until the
    contact force reaches ``preload_n``, then joint 0 is dithered with a sinusoidal speedJ of end-effector
    amplitude ``amplitude_m``; force = contact normal force. ``where="hand"``: the person holds the flange
    (period B of ``push_hold_release``, anchor fixed) and the force is the palm's force on the flange along
    the joint-0 tangent (positive when it pushes back against the displacement)."""
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    sc = sc.with_overrides({"sensor.current_noise": 0.0})
    if where == "hand":
        sc = sc.with_overrides(
            {
                "world.hand.path": "push_hold_release",
                "world.hand.t_attach": 0.0,
                "world.hand.t_push_end": 0.002,
                "world.hand.t_hold_end": 1e9,
                "world.pole": False,
            }
        )
    elif where != "pole":
        raise ValueError(f"where must be 'pole' or 'hand', got {where!r}")
    twin = Twin(sc)
    out = np.empty(len(freqs_hz), dtype=complex)
    for n, f_hz in enumerate(freqs_hz):
        twin.reset()
        d = twin.data
        v = np.zeros(6)
        _, col = _jac0(twin)
        r = float(np.linalg.norm(col))
        normal = col / r  # +q0 direction at the end effector
        if where == "pole":
            side = -1.0 if sc.get("world.contact_angle") <= twin.q0[0] else 1.0
            normal = side * normal  # into the pole
            twin.reset(q0=_with0(twin.q0, sc.get("world.contact_angle") - side * 0.002))
            # approach at 5 mm/s until the preload is reached, then hold
            for _ in range(4000):
                v[0] = side * 0.005 / r if _normal_force(twin) < preload_n else 0.0
                twin.tick(v, 40.0)
            if _normal_force(twin) <= 0:
                raise RuntimeError("the end effector does not touch the pole")
        else:
            for _ in range(250):  # let the grasp settle
                twin.tick(v, 40.0)
        w = 2.0 * math.pi * f_hz
        amp = amplitude_m / r  # rad
        n_ticks = round(cycles / f_hz / T) + round(0.5 / T)
        xs, fs, ts = [], [], []
        p0 = d.site_xpos[0].copy()
        for k in range(n_ticks):
            t = k * T
            v[0] = amp * w * math.cos(w * t) * (1 if where == "hand" else math.copysign(1.0, normal @ col))
            twin.tick(v, 40.0)
            xs.append(float((d.site_xpos[0] - p0) @ normal))
            if where == "pole":
                fs.append(_normal_force(twin))
            else:
                fs.append(-float(np.asarray(twin._palm_force()) @ normal))
            ts.append(t + T)
        keep = np.asarray(ts) > 0.5
        ts_a = np.asarray(ts)[keep]
        X = lockin(np.asarray(xs)[keep], ts_a, f_hz)
        F = lockin(np.asarray(fs)[keep], ts_a, f_hz)
        out[n] = F / X
    return out


def _with0(q: np.ndarray, q0: float) -> np.ndarray:
    q = np.array(q, dtype=float)
    q[0] = q0
    return q


def _jac0(twin: Twin) -> tuple[np.ndarray, np.ndarray]:
    m, d = twin.model, twin.data
    jp = np.zeros((3, m.nv))
    mujoco.mj_jacSite(m, d, jp, None, 0)
    return d.site_xpos[0].copy(), jp[:, 0].copy()


def velocity_response(
    scenario: Scenario | str, freqs_hz: Sequence[float], joint: int = 0, amplitude: float = 0.01, cycles: int = 6
) -> np.ndarray:
    """actual_qd / command (complex) of ``joint`` for a sinusoidal speedJ of ``amplitude`` rad/s, A* = 40."""
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    sc = sc.with_overrides({"sensor.current_noise": 0.0, "world.pole": False, "world.hand.path": "none"})
    twin = Twin(sc)
    out = np.empty(len(freqs_hz), dtype=complex)
    v = np.zeros(6)
    for n, f_hz in enumerate(freqs_hz):
        twin.reset()
        w = 2.0 * math.pi * f_hz
        n_ticks = round(cycles / f_hz / T) + round(0.3 / T)
        cmd, qd, ts = np.empty(n_ticks), np.empty(n_ticks), np.empty(n_ticks)
        for k in range(n_ticks):
            v[joint] = amplitude * math.sin(w * k * T)
            twin.tick(v, 40.0)
            cmd[k], qd[k], ts[k] = v[joint], twin.data.qvel[joint], k * T
        keep = ts > 0.3
        out[n] = lockin(qd[keep], ts[keep], f_hz) / lockin(cmd[keep], ts[keep], f_hz)
    return out


def velocity_bandwidth(scenario: Scenario | str, joint: int = 0, f_max_hz: float = 120.0) -> float:
    """The -3 dB frequency (Hz) of actual_qd over the speedJ command, relative to its response at 1 Hz
    (log-spaced sweep, then bisection on the crossing; NaN if the response stays above -3 dB to ``f_max_hz``)."""
    ref = abs(velocity_response(scenario, [1.0], joint)[0])
    grid = np.geomspace(2.0, f_max_hz, 14)
    mags = np.abs(velocity_response(scenario, grid, joint)) / ref
    below = np.flatnonzero(mags < 1.0 / math.sqrt(2.0))
    if not below.size:
        return float("nan")
    i = int(below[0])
    lo, hi = (1.0 if i == 0 else grid[i - 1]), grid[i]
    for _ in range(6):
        mid = math.sqrt(lo * hi)
        if abs(velocity_response(scenario, [mid], joint)[0]) / ref < 1.0 / math.sqrt(2.0):
            hi = mid
        else:
            lo = mid
    return float(math.sqrt(lo * hi))


def velocity_step(scenario: Scenario | str, v_step: float = 0.1, accel: float = 10.0, joint: int = 0) -> dict:
    """Fig. 6(c, d): speedJ steps from 0 to ``v_step`` rad/s at t = 0.1 s with A* = ``accel``. Returns the
    time series (t, command, target_qd, actual_qd), the dead time (first tick at which target_qd moves, minus
    the step's tick, s) and the ramp slope of target_qd (rad/s^2)."""
    sc = load_scenario(scenario) if isinstance(scenario, str) else scenario
    sc = sc.with_overrides({"sensor.current_noise": 0.0, "world.pole": False, "world.hand.path": "none"})
    twin = Twin(sc)
    n = 200
    t = np.arange(n) * T
    cmd = np.where(t >= 0.1 - 1e-12, v_step, 0.0)
    tq, qd = np.empty(n), np.empty(n)
    v = np.zeros(6)
    for k in range(n):
        v[joint] = cmd[k]
        twin.tick(v, accel)
        tq[k], qd[k] = twin.servo.v_r[joint], twin.data.qvel[joint]
    moved = np.flatnonzero(np.abs(tq) > 1e-12)
    k0 = int(np.flatnonzero(cmd)[0])
    dead = (moved[0] - k0) * T if moved.size else float("nan")
    ramp = (tq > 0.1 * v_step) & (tq < 0.9 * v_step)
    slope = float(np.polyfit(t[ramp], tq[ramp], 1)[0]) if ramp.sum() >= 2 else float("nan")
    return {"t": t + T, "command": cmd, "target_qd": tq, "actual_qd": qd, "dead_time": dead, "ramp_slope": slope}
