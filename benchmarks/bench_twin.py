"""Speed of the twin: simulated seconds per wall second of a whole rollout per scenario and controller
(twin construction, controller, recording and metrics' inputs included), the cost of one 2 ms control tick, and
both against the raw ``mj_step`` calls they contain, measured side by side on the same model.

Run: ``python benchmarks/bench_twin.py`` (one core; each figure is the best of a few repeats).
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from admitgym.control.params import LimiterParams
from admitgym.sim import Twin, load_scenario, run_scenario


def tick_cost(scenario: str, n: int = 2000, repeats: int = 7) -> tuple[float, float]:
    """(best seconds per tick, best seconds per raw physics of one tick) on the scenario's model."""
    twin = Twin(load_scenario(scenario))
    m, d = twin.model, twin.data
    v = np.zeros(6)
    v[0] = 1e-3
    best_tick = best_raw = np.inf
    for _ in range(repeats):
        twin.reset()
        t0 = time.perf_counter()
        for _ in range(n):
            twin.tick(v)
        best_tick = min(best_tick, (time.perf_counter() - t0) / n)
        twin.reset()
        t0 = time.perf_counter()
        for _ in range(n):
            mujoco.mj_step(m, d, twin.substeps)
        best_raw = min(best_raw, (time.perf_counter() - t0) / n)
    return best_tick, best_raw


def realtime_factor(scenario: str, variant: str = "cP", repeats: int = 3) -> float:
    """Simulated seconds per wall second of a whole rollout (twin construction included)."""
    sc = load_scenario(scenario)
    params = LimiterParams.paper()
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        run_scenario(sc, params, variant)
        best = min(best, time.perf_counter() - t0)
    return sc.config["duration"] / best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", nargs="*", default=["contact", "hand", "circle"])
    args = parser.parse_args()
    print(f"mujoco {mujoco.__version__}, physics step 0.5 ms, 4 substeps per 2 ms tick")
    print(
        f"{'scenario':<10}{'ctrl':<6}{'sim s / wall s':>16}{'rollout/tick [us]':>19}{'tick [us]':>11}"
        f"{'raw mj_step [us]':>18}{'rollout / raw':>15}{'tick / raw':>12}"
    )
    for name in args.scenarios:
        tick, raw = tick_cost(name)
        for variant in ("cN", "cP"):
            rt = realtime_factor(name, variant)
            per_tick = 0.002 / rt
            print(
                f"{name:<10}{variant:<6}{rt:>16.1f}{per_tick * 1e6:>19.1f}{tick * 1e6:>11.1f}{raw * 1e6:>18.1f}"
                f"{per_tick / raw:>15.2f}{tick / raw:>12.2f}"
            )


if __name__ == "__main__":
    main()
