"""Many robots per process: B twins stepped in lockstep, the controller, servo, force estimate and recording as
numpy over the batch, the physics as B ``mj_step`` calls per tick.

Each robot is a full :class:`~admitgym.sim.twin.Twin` (its own scenario, dead time, servo gains, noise stream,
pole, hand and parameters); the batch shares only the loop. Per 2 ms tick k, for all robots at once: the force
estimate f_k = dzn_[-F, F](f_g - k_t c) (eq. 38) from the readings of tick k - 1, one
:class:`~admitgym.control.admittance.BatchAdmittanceController` step per group of robots with the same variant
and controlled joints, the dead time as an index into the command history, the A* ramp of the target velocity
(leading axis, as :class:`~admitgym.sim.servo.SpeedJServo`); then per robot: the hand's force (hand scenarios),
``mj_step`` over the fractional part of the dead time, the servo's new target, ``mj_step`` over the rest of the
tick, and one gather of its readings (a view over its MjData) into the batch's buffer. The series are cut per
robot and finished by :func:`admitgym.sim.rollout.finish_rollout`, the same post-processing as
:func:`~admitgym.sim.rollout.run_scenario`, so ``run_batch(...)[i]`` equals ``run_scenario`` of robot i bit for
bit (``tests/test_sim_batch.py``).

Robots with shorter scenarios stop stepping their physics at their own end; the batch arithmetic keeps running
over them (its cost does not grow with B), and their series are cut at their own length.

Why B models and not one model holding B arms: MuJoCo's constraint solver iterates on the whole model until
the whole model converges, so B arms in one model would not reproduce B single rollouts, and the per-robot
contexts (gear, friction, pole, payload, gains, dead time) differ anyway; the per-call overhead of ``mj_step``
is about 1 us against 15-45 us of physics per tick (``benchmarks/bench_twin.py``).
"""

from __future__ import annotations

import ctypes
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from admitgym.control.admittance import BatchAdmittanceController, _check_variant
from admitgym.control.params import LimiterParams
from admitgym.control.schedule import Schedule
from admitgym.sim.rollout import (
    Rollout,
    as_scenario,
    controller_params,
    desired_position,
    finish_rollout,
    run_scenario,
)
from admitgym.sim.scenario import Scenario
from admitgym.sim.servo import ACCEL_RANGE
from admitgym.sim.twin import Twin

#: Robots per lockstep chunk. The per-tick numpy work is shared by the chunk, but the chunk's MuJoCo models and
#: data (about 60 kB per robot) must come back into the core's cache every tick: measured on the 2-core machine,
#: the raw physics of 64 arms in lockstep was 18 % slower than of 64 arms one after the other (8 arms: 4 %).
#: At B = 64 (contact, twins built), chunks of 8, 12, 16, 24, 32, 64 ran at 1.25, 1.20, 1.15-1.20, 1.17,
#: 1.21-1.22 and 1.23x the raw physics (two runs, best of 4 each).
MAX_BATCH = 16

# columns of a robot's readings in the batch buffer (after each tick); the last column stays 0
_Q, _QD, _G, _EE, _ACT = slice(0, 6), slice(6, 12), slice(12, 18), slice(18, 21), 21


@dataclass
class _Robot:
    """One robot of a batch: its twin, controller settings and loop constants."""

    index: int
    scenario: Scenario
    twin: Twin
    params: LimiterParams | Schedule
    variant: str
    joints: tuple[int, ...]
    n: int  # ticks
    q0: np.ndarray  # controlled joints' start, rad
    pd: np.ndarray  # desired position over the batch's ticks, (n_max, nc)


def _robot(
    i: int, scenario: Any, params: LimiterParams | Schedule | None, variant: str, seed: int | None, twin: Twin | None
):
    sc = as_scenario(scenario)
    cfg = sc.config
    p = controller_params(cfg, params)
    seed = cfg["seed"] if seed is None else int(seed)
    if twin is None:
        twin = Twin(sc, seed=seed)
    twin.reset(seed=seed)
    accel = float(cfg["servo"]["accel_limit"])
    if not ACCEL_RANGE[0] <= accel <= ACCEL_RANGE[1]:
        raise ValueError(f"speedJ acceleration must lie in {list(ACCEL_RANGE)} rad/s^2, got {accel}")
    if twin.model.nu != 12:  # pragma: no cover - the model has a position and a velocity actuator per joint
        raise RuntimeError(f"the twin's model has {twin.model.nu} actuators, expected 12")
    joints = tuple(cfg["controller"]["joints"])
    n = round(cfg["duration"] / twin.period)
    return _Robot(i, sc, twin, p, _check_variant(variant), joints, n, twin.q[list(joints)], np.empty(0))


def run_batch(
    scenarios: Sequence[Scenario | Mapping[str, Any] | str],
    params_list: Sequence[LimiterParams | Schedule | None] | LimiterParams | Schedule | None = None,
    variants: Sequence[str] | str = "cP",
    seeds: Sequence[int | None] | int | None = None,
    twins: Sequence[Twin | None] | None = None,
    max_batch: int = MAX_BATCH,
) -> list[Rollout]:
    """Run B scenarios in lockstep; robot i is ``run_scenario(scenarios[i], params_list[i], variants[i],
    seeds[i])``, and its :class:`~admitgym.sim.rollout.Rollout` is the same, bit for bit.

    ``params_list``, ``variants`` and ``seeds`` are one value per robot or one value for all (``None``: Table 1,
    the scenario's seed). ``twins`` (optional, one per robot, each built from its robot's scenario and used by
    no other robot of the batch) skips the twins' construction: a caller that runs the same contexts again
    (other profiles, other seeds) can keep them. At most ``max_batch`` robots step in lockstep; more run as
    consecutive lockstep chunks (see :data:`MAX_BATCH`).
    """
    scenarios = list(scenarios)
    b = len(scenarios)
    if b == 0:
        return []

    def per_robot(x: Any, name: str) -> list[Any]:
        if x is None or isinstance(x, (LimiterParams, Schedule, str, int)):
            return [x] * b
        x = list(x)
        if len(x) != b:
            raise ValueError(f"{name} has {len(x)} entries for {b} scenarios")
        return x

    plist, vlist = per_robot(params_list, "params_list"), per_robot(variants, "variants")
    slist = per_robot(seeds, "seeds")
    tlist = per_robot(twins, "twins") if twins is not None else [None] * b
    if len({id(t) for t in tlist if t is not None}) != sum(t is not None for t in tlist):
        raise ValueError("twins: each robot of a batch needs its own twin")
    robots = [_robot(i, *args) for i, args in enumerate(zip(scenarios, plist, vlist, slist, tlist))]
    # lockstep chunks of robots of similar length and the same controller, small enough that their models and
    # data stay in the core's cache between ticks
    order = sorted(robots, key=lambda r: (-r.n, r.variant, r.joints))
    out: list[Rollout | None] = [None] * b
    for start in range(0, b, max_batch):
        chunk = order[start : start + max_batch]
        if len(chunk) == 1:  # nothing to share: the scalar loop is faster, and gives the same numbers
            r = chunk[0]
            out[r.index] = run_scenario(r.scenario, plist[r.index], r.variant, slist[r.index], r.twin)
            continue
        for r, rollout in zip(chunk, _Lockstep(chunk).run()):
            out[r.index] = rollout
    return out  # type: ignore[return-value]


class _Lockstep:
    """The loop state of robots stepped in lockstep (arrays over the robots) and the loop itself.

    Per tick only the controlled joints enter the arithmetic (force estimate, controller, servo): a joint that
    is not controlled gets v = 0, so its servo target stays 0. The full readings of every tick are kept in one
    buffer per tick and turned into the motor torque and current series after the loop, with the same
    arithmetic as :class:`~admitgym.sim.twin.Twin` (tau = link + rotor actuator force, c = tau / k_t + noise).
    """

    def __init__(self, robots: list[_Robot]) -> None:
        self.robots = robots
        B = len(robots)
        twins = [r.twin for r in robots]
        T = twins[0].period
        if any(tw.period != T for tw in twins):  # pragma: no cover - the twin's period is fixed
            raise ValueError("all robots of a batch must share the control period")
        self.T = T
        self.n_max = n_max = max(r.n for r in robots)
        t_ticks = np.arange(n_max) * T
        for r in robots:
            r.pd = desired_position(r.scenario.config, t_ticks)
        self.kt = np.array([tw.torque_constants for tw in twins])
        flex = np.array([tw.flexible for tw in twins], dtype=bool)
        motor = np.array([tw._motor_dof for tw in twins])
        nv = max(tw.model.nv for tw in twins)
        self.width = w = _ACT + nv + 1
        zero = w - 1
        self.buf = np.zeros((B, w))  # the readings after the last tick, one row per robot
        # columns of buf: the motor-side dof's actuator force (the servo's torque), and the rotor's actuator force
        # that adds to the link's in the motor torque (the zero column for a rigid joint)
        self.col_motor = _ACT + motor
        self.col_rotor = np.where(flex, _ACT + motor, zero)
        rows = np.arange(B)[:, None]
        self.i_link = rows * w + _ACT + np.arange(6)  # flat indices into buf
        self.i_motor = rows * w + self.col_rotor
        # noise of every reading (reset and after each tick), drawn from each twin's stream as tick() draws it
        self.noise = np.stack([tw._noise_rows(n_max) for tw in twins], axis=1)  # (n_max + 1, B, 6)
        delay = np.array([tw.servo.delay_ticks for tw in twins])
        accel = [float(r.scenario.config["servo"]["accel_limit"]) for r in robots]
        step = np.array([a * tw.servo.T for a, tw in zip(accel, twins)])  # A* T
        # controller groups: same variant and controlled joints
        keys: dict[tuple[str, tuple[int, ...]], list[int]] = {}
        for i, r in enumerate(robots):
            keys.setdefault((r.variant, r.joints), []).append(i)
        self.groups = []
        for (variant, joints), idx in keys.items():
            g = np.array(idx)
            jl = list(joints)
            ctrl = BatchAdmittanceController([robots[i].params for i in idx], variant, len(jl), len(idx))
            ctrl.reset(np.array([robots[i].q0 for i in idx]), np.array([robots[i].pd[0] for i in idx]))
            F = np.array([np.asarray(robots[i].scenario.config["sensor"]["dead_zone"], dtype=float) for i in idx])
            F = F[:, jl]
            gr = g[:, None]
            self.groups.append(
                _Group(
                    rows=g, joints=jl, ctrl=ctrl, F=F, nF=-F, pd=np.stack([robots[i].pd for i in idx], axis=1),
                    i_link=self.i_link[gr, jl], i_motor=self.i_motor[gr, jl], i_grav=gr * w + _G.start + np.array(jl),
                    i_ctrl=(gr * 12 + np.array(jl), gr * 12 + 6 + np.array(jl)), kt=self.kt[gr, jl],
                    noise=np.ascontiguousarray(self.noise[:, g][:, :, jl]), delay=delay[g], step=step[g],
                )
            )  # fmt: skip

    def _physics(self, ctrl12: np.ndarray) -> list[tuple]:
        """Per robot: (row, model, data, fractional dead-time substeps, the rest, its ctrl and its row of ``ctrl12``,
        the twin if a hand acts on it, and the gather of its readings: a float64 view over its MjData from
        actual_q to the last reading, the indices of the readings in it, and its row of the buffer)."""
        out = []
        for i, r in enumerate(self.robots):
            tw = r.twin
            m, d = tw.model, tw.data
            rem = tw.servo.delay_substeps
            fields = [d.qpos[:6], d.qvel[:6], d.qfrc_gravcomp[:6], d.site_xpos[0], d.qfrc_actuator]
            raw, idx = _span(fields)
            row = self.buf[i, : _ACT + m.nv]
            hand = tw if tw.hand is not None else None
            out.append((i, m, d, rem, tw.substeps - rem, d.ctrl, ctrl12[i], hand, raw, idx, row, tw))
        return out

    def run(self) -> list[Rollout]:
        robots, buf, n_max = self.robots, self.buf, self.n_max
        B = len(robots)
        ctrl12 = np.zeros((B, 12))  # the servos' targets (v_r, twice: position and velocity actuator)
        ctrl_flat = ctrl12.ravel()
        phys = self._physics(ctrl12)
        for p in phys:
            p[8].take(p[9], out=p[10])
        flat = buf.ravel()
        reads = np.empty((n_max + 1, B, self.width))  # reads[k]: the readings after k ticks
        reads[0] = buf
        ncon = np.zeros((n_max, B), dtype=int)
        nc = [0] * B  # this tick's contact counts
        hf = np.zeros((n_max, B, 3))
        anchor = np.full((n_max, B, 3), np.nan)
        groups = self.groups
        for g in groups:
            g.start(n_max)
        ends = sorted({r.n for r in robots})
        active = phys
        for k in range(n_max):
            if k == ends[0]:
                ends.pop(0)
                active = [p for p in active if robots[p[0]].n > k]
                nc = [0] * B
            for g in groups:
                # the force estimate from the readings after tick k - 1: eq. (38), as Twin.current and run_scenario
                c = flat.take(g.i_link)
                c += flat.take(g.i_motor)  # tau
                c /= g.kt
                c += g.noise[k]  # actual_current
                x = flat.take(g.i_grav)
                x -= g.kt * c
                f = x - np.minimum(np.maximum(x, g.nF), g.F)  # dzn_[-F, F](x), eq. (38b)
                g.q_rec[k] = g.ctrl.step(f, g.pd[k])
                g.f_rec[k] = f
                if g.active_rec is not None:
                    g.active_rec[k] = g.ctrl.active_set
                kd = k + g.dmax
                g.hist[kd] = g.ctrl.velocity
                # the servo: the command of tick k - D reaches it; A* ramp on the leading axis (SpeedJServo.update)
                v_r = g.v_r
                dv = g.hist[kd - g.delay, g.ar] - v_r
                m = np.abs(dv).max(axis=1)
                big = m > g.step
                if big.any():
                    dv[big] = dv[big] * (g.step[big] / m[big])[:, None]
                v_r += dv
                g.vr_rec[k] = v_r
                ctrl_flat.put(g.i_ctrl[0], v_r)
                ctrl_flat.put(g.i_ctrl[1], v_r)
            for i, mdl, d, rem, rest, ctrl, c12, tw, raw, idx, row, _ in active:
                if tw is not None:
                    hf[k, i] = tw._hand_push()
                if rem:
                    mujoco.mj_step(mdl, d, rem)
                ctrl[:] = c12
                mujoco.mj_step(mdl, d, rest)
                if tw is not None:
                    if not tw._hand_on:
                        tw._hand_follow()
                    if tw.hand.attached:
                        anchor[k, i] = tw.hand.anchor
                raw.take(idx, out=row)  # the readings, one gather
                nc[i] = d.ncon
            ncon[k] = nc
            reads[k + 1] = buf
        return self._finish(reads, ncon, hf, anchor)

    def _finish(self, reads: np.ndarray, ncon: np.ndarray, hf: np.ndarray, anchor: np.ndarray) -> list[Rollout]:
        after = reads[1:]  # (n_max, B, width): the readings after each tick
        n_max, B = after.shape[:2]
        servo_tau = np.take_along_axis(after, self.col_motor[None], axis=2)
        tau = after[:, :, _ACT : _ACT + 6] + np.take_along_axis(after, self.col_rotor[None], axis=2)  # motor torque
        cur = tau / self.kt  # actual_current (Twin.current)
        cur += self.noise[1:]
        tqd = np.zeros((n_max, B, 6))
        out: list[Rollout] = [None] * B  # type: ignore[list-item]
        for g in self.groups:
            tqd[:, g.rows[:, None], g.joints] = g.vr_rec
            for col, i in enumerate(g.rows):
                r = self.robots[i]
                n = r.n
                rec = {
                    "q": g.q_rec[:n, col].copy(), "f": g.f_rec[:n, col].copy(), "current": cur[:n, i].copy(),
                    "q_meas": after[:n, i, _Q].copy(), "qd_meas": after[:n, i, _QD].copy(),
                    "target_qd": tqd[:n, i].copy(), "motor_torque": tau[:n, i].copy(),
                    "servo_torque": servo_tau[:n, i].copy(), "ncon": ncon[:n, i].copy(), "ee": after[:n, i, _EE].copy(),
                    "hand_force": hf[:n, i].copy(), "anchor": anchor[:n, i].copy(),
                }  # fmt: skip
                if isinstance(r.params, Schedule):  # as run_scenario records it
                    rec["active"] = g.active_rec[:n, col].copy()
                out[i] = finish_rollout(
                    r.scenario,
                    r.variant,
                    r.params,
                    r.q0,
                    g.pd[:n, col].copy(),
                    rec,
                    r.twin.torque_constants,
                    r.twin.torque_limits,
                    self.T,
                )
        return out


def _span(fields: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """One float64 view over the memory that holds ``fields`` (views into one MjData, whose arrays sit in one
    allocation for its lifetime) and the indices of their elements in it, in order: one ``take`` reads them all,
    for a third of the time of one copy per field. The view is checked against the fields; use it only while the
    MjData lives."""
    addrs = [f.ctypes.data for f in fields]
    lo = min(addrs)
    hi = max(a + f.nbytes for a, f in zip(addrs, fields))
    if any(f.dtype != np.float64 or not f.flags.c_contiguous or (a - lo) % 8 for a, f in zip(addrs, fields)):
        raise RuntimeError("the readings are not contiguous float64 arrays")  # pragma: no cover
    if hi - lo > 1 << 20:  # pragma: no cover - MuJoCo keeps mjData's arrays in one buffer
        raise RuntimeError(f"the readings span {hi - lo} bytes of MjData: not one buffer")
    raw = np.ctypeslib.as_array((ctypes.c_double * ((hi - lo) // 8)).from_address(lo))
    idx = np.concatenate([(a - lo) // 8 + np.arange(f.size) for a, f in zip(addrs, fields)])
    if not np.array_equal(raw[idx], np.concatenate([f.ravel() for f in fields])):  # pragma: no cover
        raise RuntimeError("the view over MjData does not hold the readings")
    return raw, idx


@dataclass
class _Group:
    """Robots of a lockstep chunk with the same controller variant and controlled joints (nc of them): their
    controller, dead zones, desired positions, servos and records; the index arrays pick their controlled joints
    out of the chunk's buffers."""

    rows: np.ndarray  # the robots' rows in the chunk
    joints: list[int]
    ctrl: BatchAdmittanceController
    F: np.ndarray  # dead zone, Nm, (Bg, nc)
    nF: np.ndarray
    pd: np.ndarray  # (n_max, Bg, nc)
    i_link: np.ndarray  # flat indices into the readings: the link's actuator force
    i_motor: np.ndarray  # the rotor's (or the zero column)
    i_grav: np.ndarray  # f_g
    i_ctrl: tuple[np.ndarray, np.ndarray]  # flat indices into the chunk's ctrl (position, velocity actuator)
    kt: np.ndarray  # torque constants (Bg, nc)
    noise: np.ndarray  # current noise of every reading, (n_max + 1, Bg, nc)
    delay: np.ndarray  # dead time in whole ticks (Bg,)
    step: np.ndarray  # A* T (Bg,)

    def start(self, n_max: int) -> None:
        bg, nc = self.kt.shape
        self.dmax = int(self.delay.max())
        self.hist = np.zeros((n_max + self.dmax, bg, nc))  # hist[k + dmax]: the command v_k
        self.ar = np.arange(bg)
        self.v_r = np.zeros((bg, nc))  # the servos' target velocities (the other joints' stay 0)
        self.q_rec, self.f_rec, self.vr_rec = (np.empty((n_max, bg, nc)) for _ in range(3))
        scheduled = any(isinstance(p, Schedule) for p in self.ctrl.params)
        self.active_rec = np.zeros((n_max, bg, nc), dtype=np.int64) if scheduled else None
