"""Speed of the twin: the whole rollout per robot against its raw physics, for one robot through
``run_scenario`` and for B = 1, 8, 64 robots in lockstep through ``admitgym.sim.batch.run_batch``.

"Whole rollout" is what a tuner pays per episode: the twin's construction, the controller, servo, force
estimate and recording, the post-processing into a ``Rollout`` and the episode's metrics
(``admitgym.envs.scoring.episode_metrics``). "Raw physics" is the ``mj_step`` calls of the same trajectory and
nothing else: each robot's recorded servo targets replayed into its own model (the ctrl assignment and the
``mj_step`` calls of every tick, split at the fractional dead time as the twin splits them), so contact and
free motion cost what they cost in the rollout. The robots are held-out contexts (dead time, PD frequency,
pole stiffness, payload drawn from ``configs/envs/limiter_tuning.yaml``'s ``heldout`` set), one core, the
figures interleaved (raw, single, batch of each B in turn) and the best of ``--repeats``.

Run: ``python benchmarks/bench_twin.py [--scenario contact] [--repeats 3] [--sizes 1 8 64]``
"""

from __future__ import annotations

import argparse
import os
import time

import mujoco
import numpy as np

from admitgym.control.params import LimiterParams
from admitgym.envs.context import context_set, load_env_config
from admitgym.envs.scoring import episode_metrics
from admitgym.sim import Twin, load_scenario, run_scenario
from admitgym.sim.batch import run_batch


def contexts(scenario: str, n: int, seed: int = 0) -> list:
    cs = context_set({**load_env_config(), "scenarios": [scenario]}, "heldout")
    rng = np.random.default_rng(seed)
    return [cs.sample(rng) for _ in range(n)]


def replay(scenario, target_qd: np.ndarray) -> float:
    """Seconds of the raw physics of a rollout: its servo targets replayed, the mj_step calls alone."""
    twin = Twin(scenario)
    twin.reset()
    m, d = twin.model, twin.data
    rem, rest = twin.servo.delay_substeps, twin.substeps - twin.servo.delay_substeps
    ctrl = d.ctrl
    targets = np.hstack([target_qd, target_qd])
    t0 = time.perf_counter()
    for row in targets:
        if rem:
            mujoco.mj_step(m, d, rem)
        ctrl[:] = row
        mujoco.mj_step(m, d, rest)
    return time.perf_counter() - t0


def whole_single(scenarios, params) -> float:
    t0 = time.perf_counter()
    for sc in scenarios:
        episode_metrics(run_scenario(sc, params, "cP"))
    return time.perf_counter() - t0


def whole_batch(scenarios, params) -> float:
    t0 = time.perf_counter()
    for r in run_batch(scenarios, params, "cP"):
        episode_metrics(r)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="contact")
    ap.add_argument("--sizes", type=int, nargs="*", default=[1, 8, 64])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    params = LimiterParams.paper()
    ctx = contexts(args.scenario, max(args.sizes))
    scen = [load_scenario(args.scenario, c.overrides()) for c in ctx]
    dur = scen[0].config["duration"]
    targets = [r.target_qd for r in run_batch(scen, params, "cP")]  # the trajectories to replay
    best: dict[tuple[str, int], float] = {}

    def keep(key, seconds):
        best[key] = min(best.get(key, np.inf), seconds)

    for _ in range(args.repeats):
        for b in args.sizes:
            keep(("raw", b), sum(replay(sc, tq) for sc, tq in zip(scen[:b], targets[:b])))
            keep(("single", b), whole_single(scen[:b], params))
            keep(("batch", b), whole_batch(scen[:b], params))
    load = os.getloadavg()[0]
    print(f"mujoco {mujoco.__version__}; {args.scenario}, {dur:g} s per rollout, cP, held-out contexts; one core;")
    if scen[0].config["world"]["hand"]["path"] != "none":
        print("(raw: the servo targets replayed without the hand's forces, which are Python; an estimate)")
    print(f"best of {args.repeats} interleaved repeats; load average {load:.2f} on {os.cpu_count()} cores")
    print(
        f"{'B':>4}{'raw [ms/robot]':>16}{'run_scenario [ms]':>19}{'run_batch [ms]':>16}"
        f"{'single / raw':>14}{'batch / raw':>13}{'sim s / wall s':>16}"
    )
    for b in args.sizes:
        raw, one, bat = best[("raw", b)] / b, best[("single", b)] / b, best[("batch", b)] / b
        print(
            f"{b:>4}{raw * 1e3:>16.1f}{one * 1e3:>19.1f}{bat * 1e3:>16.1f}{one / raw:>14.2f}{bat / raw:>13.2f}"
            f"{dur / bat:>16.1f}"
        )


if __name__ == "__main__":
    main()
