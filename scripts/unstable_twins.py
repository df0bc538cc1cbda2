"""Which of the evaluation's twins are physically unstable in a scenario: each twin of a context set (the held-out
twins by default) at the scenario's nominal context, Table 1 (cP) and cN, the share of ticks with a joint at its
torque cap (the ensemble's validity rule leaves a run out above 5 %), per joint, the true 15 Hz high-pass
vibration per joint, and the twin's gear and palm damping, the parameters such twins lean towards
(docs/twin.md, docs/circle-per-joint.md).

    python scripts/unstable_twins.py [--scenario circle] [--contexts heldout] [--seed 0]
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from admitgym.control.params import LimiterParams
from admitgym.envs.context import Context
from admitgym.envs.scoring import episode_metrics
from admitgym.evaluation.episodes import MAX_SATURATED_FRACTION, plan_env
from admitgym.sim.rollout import run_scenario
from admitgym.sim.scenario import load_scenario

SHOWN = ("robot.gear_damping*", "world.hand.palm_damping", "world.hand.palm_stiffness")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", default="circle", choices=["contact", "hand", "circle"])
    ap.add_argument("--contexts", default="heldout", choices=["heldout", "train", "extrapolate"])
    ap.add_argument("--seed", type=int, default=0, help="sensor-noise seed of every run")
    args = ap.parse_args()
    env = plan_env(args.contexts, args.scenario)
    values = env._twin_values
    print(f"{args.scenario}, the {env.n_twins} {args.contexts} twins at the nominal context; unstable: both above "
          f"{MAX_SATURATED_FRACTION:.0%} of the ticks at a torque cap")  # fmt: skip
    for i in range(env.n_twins):
        ctx = replace(Context(scenario=args.scenario), twin=i)
        scenario = load_scenario(args.scenario, {**env.overrides_for(ctx), **ctx.overrides()})
        cells, unstable = [], True
        for variant in ("cP", "cN"):
            r = run_scenario(scenario, LimiterParams.paper(), variant, seed=args.seed)
            m = episode_metrics(r)
            sat = np.asarray(r.saturated)
            frac = float(np.any(sat, axis=1).mean())
            unstable &= frac > MAX_SATURATED_FRACTION
            cells.append(
                f"{variant}: capped {frac:6.1%} (per joint {np.round(sat.mean(axis=0), 2).tolist()}), "
                f"vibration {np.round(m['vibration_joints'], 3).tolist()} Nm"
            )
        shown = ", ".join(f"{k} {float(np.mean(values[i][k])):.3g}" for k in SHOWN if k in values[i])
        print(f"twin {i:2d}{' UNSTABLE' if unstable else ''}: {shown}")
        for c in cells:
            print(f"    {c}")
    env.close()


if __name__ == "__main__":
    main()
