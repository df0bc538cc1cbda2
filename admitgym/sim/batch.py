"""Many robots per process: B twins stepped in lockstep, the controller, servo, force estimate and recording as
numpy over the batch, the physics as B ``mj_step`` calls per tick.

Each robot is a full :class:`~admitgym.sim.twin.Twin` (its own scenario, dead time, servo gains, noise stream,
pole, hand and parameters); the batch shares only the loop. Per 2 ms tick k, for all robots at once: the force
estimate f_k = dzn_[-F, F](f_g - k_t c) (eq. 38) from the readings of tick k - 1, one
:class:`~admitgym.control.admittance.BatchAdmittanceController` step per group of robots with the same variant
and controlled joints, the dead time as an index into the command history, the A* ramp of the target velocity
(leading axis, as :class:`~admitgym.sim.servo.SpeedJServo`); then per robot: the hand's force (hand scenarios),
``mj_step`` over the fractional part of the dead time, the servo's new target, ``mj_step`` over the rest of the
tick, and five copies of its readings into the batch's buffer. The series are cut per robot and finished by
:func:`admitgym.sim.rollout.finish_rollout`, the same post-processing as :func:`~admitgym.sim.rollout.run_scenario`,
so ``run_batch(...)[i]`` equals ``run_scenario`` of robot i bit for bit (``tests/test_sim_batch.py``).

Robots with shorter scenarios stop stepping their physics at their own end; the batch arithmetic keeps running
over them (its cost does not grow with B), and their series are cut at their own length.

Why B models and not one model holding B arms: MuJoCo's constraint solver iterates on the whole model until
the whole model converges, so B arms in one model would not reproduce B single rollouts, and the per-robot
contexts (gear, friction, pole, payload, gains, dead time) differ anyway; the per-call overhead of ``mj_step``
is about 1 us against 15-45 us of physics per tick (``benchmarks/bench_twin.py``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from admitgym.control.admittance import BatchAdmittanceController, _check_variant
from admitgym.control.params import LimiterParams
from admitgym.sim.rollout import Rollout, as_scenario, controller_params, desired_position, finish_rollout
from admitgym.sim.scenario import Scenario
from admitgym.sim.servo import ACCEL_RANGE
from admitgym.sim.twin import Twin

# columns of a robot's readings in the batch buffer (after each tick)
_Q, _QD, _G, _EE, _ACT = slice(0, 6), slice(6, 12), slice(12, 18), slice(18, 21), 21


@dataclass
class _Robot:
    """One robot of a batch: its twin, controller settings and loop constants."""

    index: int
    scenario: Scenario
    twin: Twin
    params: LimiterParams
    variant: str
    joints: tuple[int, ...]
    n: int  # ticks
    q0: np.ndarray  # controlled joints' start, rad
    pd: np.ndarray  # desired position over the batch's ticks, (n_max, nc)


def _robot(i: int, scenario: Any, params: LimiterParams | None, variant: str, seed: int | None, twin: Twin | None):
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
    params_list: Sequence[LimiterParams | None] | LimiterParams | None = None,
    variants: Sequence[str] | str = "cP",
    seeds: Sequence[int | None] | int | None = None,
    twins: Sequence[Twin | None] | None = None,
) -> list[Rollout]:
    """Run B scenarios in lockstep; robot i is ``run_scenario(scenarios[i], params_list[i], variants[i],
    seeds[i])``, and its :class:`~admitgym.sim.rollout.Rollout` is the same, bit for bit.

    ``params_list``, ``variants`` and ``seeds`` are one value per robot or one value for all (``None``: Table 1,
    the scenario's seed). ``twins`` (optional, one per robot, each built from its robot's scenario and used by
    no other robot of the batch) skips the twins' construction: a caller that runs the same contexts again
    (other profiles, other seeds) can keep them.
    """
    scenarios = list(scenarios)
    b = len(scenarios)
    if b == 0:
        return []

    def per_robot(x: Any, name: str) -> list[Any]:
        if x is None or isinstance(x, (LimiterParams, str, int)):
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
    return _Lockstep(robots).run()


class _Lockstep:
    """The batch's loop state (arrays over the B robots) and the loop itself."""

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
        self.delay = np.array([tw.servo.delay_ticks for tw in twins])
        accel = [float(r.scenario.config["servo"]["accel_limit"]) for r in robots]
        self.step = np.array([a * tw.servo.T for a, tw in zip(accel, twins)])  # A* T
        self.flex = np.array([tw.flexible for tw in twins], dtype=bool)
        self.motor = np.array([tw._motor_dof for tw in twins])
        nv = max(tw.model.nv for tw in twins)
        self.buf = np.zeros((B, _ACT + nv))  # the readings after the last tick, one row per robot
        # noise of every reading (reset and after each tick), drawn from each twin's stream as tick() draws it
        self.noise = np.stack([tw._noise_rows(n_max) for tw in twins], axis=1)  # (n_max + 1, B, 6)
        # controller groups: same variant and controlled joints
        keys: dict[tuple[str, tuple[int, ...]], list[int]] = {}
        for r in robots:
            keys.setdefault((r.variant, r.joints), []).append(r.index)
        self.groups = []
        for (variant, joints), rows in keys.items():
            idx = np.array(rows)
            ctrl = BatchAdmittanceController([robots[i].params for i in rows], variant, len(joints), len(rows))
            ctrl.reset(np.array([robots[i].q0 for i in rows]), np.array([robots[i].pd[0] for i in rows]))
            F = np.array([np.asarray(robots[i].scenario.config["sensor"]["dead_zone"], dtype=float) for i in rows])
            F = F[:, list(joints)]
            pd = np.stack([robots[i].pd for i in rows], axis=1)  # (n_max, len(rows), nc)
            self.groups.append((idx, list(joints), ctrl, F, -F, pd))

    def _physics(self):
        """Per robot: (row, model, data, fractional dead-time substeps, the rest, ctrl view, the twin if a hand
        acts on it, the (buffer view, MjData view) pairs to copy after the tick)."""
        out = []
        for r in self.robots:
            tw = r.twin
            m, d = tw.model, tw.data
            rem = tw.servo.delay_substeps
            row = self.buf[r.index]
            nv = m.nv
            copies = (
                (row[_Q], d.qpos[:6]), (row[_QD], d.qvel[:6]), (row[_G], d.qfrc_gravcomp[:6]),
                (row[_EE], d.site_xpos[0]), (row[_ACT : _ACT + nv], d.qfrc_actuator),
            )  # fmt: skip
            out.append((r.index, m, d, rem, tw.substeps - rem, d.ctrl, tw if tw.hand is not None else None, copies))
        return out

    def _read(self, phys) -> None:
        for _, _, _, _, _, _, _, copies in phys:
            for dst, src in copies:
                dst[:] = src

    def run(self) -> list[Rollout]:
        robots, buf, n_max, T = self.robots, self.buf, self.n_max, self.T
        B = len(robots)
        rows = np.arange(B)
        phys = self._physics()
        self._read(phys)
        kt, flex, motor, delay, step = self.kt, self.flex, self.motor, self.delay, self.step
        act_motor = _ACT + motor
        dmax = int(delay.max())
        hist = np.zeros((n_max + dmax, B, 6))  # hist[k + dmax]: the command v_k of tick k
        v_r = np.zeros((B, 6))  # the servos' target velocities
        ctrl12 = np.zeros((B, 12))
        # the recorded series, (n_max, B, ...)
        cur = np.empty((n_max, B, 6))
        tau_rec, servo_tau, tqd = np.empty((n_max, B, 6)), np.empty((n_max, B, 6)), np.empty((n_max, B, 6))
        reads = np.empty((n_max, B, _EE.stop))
        ncon = np.zeros((n_max, B), dtype=int)
        hf = np.zeros((n_max, B, 3))
        anchor = np.full((n_max, B, 3), np.nan)
        q_rec = [np.empty((n_max, len(g[0]), len(g[1]))) for g in self.groups]
        f_rec = [np.empty_like(x) for x in q_rec]

        def latch() -> np.ndarray:
            # motor torque: the link's actuator force plus the rotor's servo of a two-mass joint (Twin._latch_torque)
            a_motor = buf[rows[:, None], act_motor]
            return buf[:, _ACT : _ACT + 6] + np.where(flex, a_motor, 0.0), a_motor

        tau, _ = latch()
        c = tau / kt + self.noise[0]  # actual_current at reset
        ends = sorted({r.n for r in robots})
        active = phys
        for k in range(n_max):
            if k == ends[0]:
                ends.pop(0)
                active = [p for p in active if robots[p[0]].n > k]
            x_all = buf[:, _G] - kt * c
            v_cmd = hist[k + dmax]
            for gi, (idx, joints, ctrl, F, nF, pd) in enumerate(self.groups):
                x = x_all[idx][:, joints]
                f = x - np.minimum(np.maximum(x, nF), F)  # dzn_[-F, F](x), eq. (38b)
                q_rec[gi][k] = ctrl.step(f, pd[k])
                f_rec[gi][k] = f
                v_cmd[idx[:, None], joints] = ctrl.velocity
            # the servo: the command of tick k - D reaches it; A* ramp on the leading axis (SpeedJServo.update)
            dv = hist[k + dmax - delay, rows] - v_r
            m = np.abs(dv).max(axis=1)
            big = m > step
            if big.any():
                dv[big] = dv[big] * (step[big] / m[big])[:, None]
            v_r += dv
            ctrl12[:, :6] = v_r
            ctrl12[:, 6:] = v_r
            tqd[k] = v_r
            for i, mdl, d, rem, rest, ctrl_view, tw, copies in active:
                if tw is not None:
                    hf[k, i] = tw._hand_push()
                if rem:
                    mujoco.mj_step(mdl, d, rem)
                ctrl_view[:] = ctrl12[i]
                mujoco.mj_step(mdl, d, rest)
                if tw is not None:
                    if not tw._hand_on:
                        tw._hand_follow()
                    if tw.hand.attached:
                        anchor[k, i] = tw.hand.anchor
                for dst, src in copies:
                    dst[:] = src
                ncon[k, i] = d.ncon
            tau, a_motor = latch()
            c = tau / kt + self.noise[k + 1]
            cur[k] = c
            tau_rec[k] = tau
            servo_tau[k] = a_motor
            reads[k] = buf[:, : _EE.stop]
        out: list[Rollout | None] = [None] * B
        for gi, (idx, _, _, _, _, pd) in enumerate(self.groups):
            for col, i in enumerate(idx):
                r = robots[i]
                n = r.n
                rec = {
                    "q": q_rec[gi][:n, col].copy(), "f": f_rec[gi][:n, col].copy(), "current": cur[:n, i].copy(),
                    "q_meas": reads[:n, i, _Q].copy(), "qd_meas": reads[:n, i, _QD].copy(),
                    "target_qd": tqd[:n, i].copy(), "motor_torque": tau_rec[:n, i].copy(),
                    "servo_torque": servo_tau[:n, i].copy(), "ncon": ncon[:n, i].copy(), "ee": reads[:n, i, _EE].copy(),
                    "hand_force": hf[:n, i].copy(), "anchor": anchor[:n, i].copy(),
                }  # fmt: skip
                out[i] = finish_rollout(
                    r.scenario,
                    r.variant,
                    r.params,
                    r.q0,
                    pd[:n, col].copy(),
                    rec,
                    r.twin.torque_constants,
                    r.twin.torque_limits,
                    T,
                )
        return out  # type: ignore[return-value]
