"""Which of the evaluation's twins are physically unstable in a scenario: each twin of a context set (the held-out
twins by default) at the scenario's nominal context, Table 1 (cP) and cN, the share of ticks with a joint at its
torque cap (the ensemble's validity rule leaves a run out above 5 %), per joint, the true 15 Hz high-pass
vibration per joint, and the twin's gear and palm damping, the parameters such twins lean towards
(docs/twin.md, docs/circle-per-joint.md).

    python scripts/unstable_twins.py [--scenario circle] [--contexts heldout] [--seed 0]
    python scripts/unstable_twins.py --twin 6      # that twin's episodes of the evaluation's plan, by payload

With ``--twin N`` it runs instead that twin's episodes of the evaluation's plan (the whole grid x ``--seeds``
replicates, as ``admitgym evaluate`` draws them) with Table 1 and cN, and prints each episode's context and its
share of ticks at the cap.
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
    ap.add_argument("--twin", type=int, default=None, help="run this twin's episodes of the evaluation's plan")
    ap.add_argument("--seeds", type=int, default=5, help="replicates per context of that plan (default 5)")
    args = ap.parse_args()
    if args.twin is not None:
        return plan_twin(args)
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


def plan_twin(args: argparse.Namespace) -> None:
    """The episodes of one twin in the evaluation's plan, Table 1 and cN, at the cap or not."""
    from admitgym.evaluation.episodes import plan_episodes

    plan = [e for e in plan_episodes([args.scenario], None, args.contexts, 0, seeds=args.seeds) if e.twin == args.twin]
    print(f"{args.scenario}, twin {args.twin}: {len(plan)} episodes of the {args.contexts} plan (x {args.seeds})")
    for ep in plan:
        ov = ep.overrides_dict()
        scenario = load_scenario(ep.scenario, ov)
        fracs = []
        for variant in ("cP", "cN"):
            r = run_scenario(scenario, LimiterParams.paper(), variant, seed=ep.seed)
            fracs.append(float(np.any(np.asarray(r.saturated), axis=1).mean()))
        ctx = ", ".join(f"{k} {ov[k]:g}" for k in ("servo.dead_time", "servo.pd_frequency_hz", "robot.payload"))
        print(f"  {ctx}, noise seed {ep.seed}: capped Table 1 {fracs[0]:6.1%}, cN {fracs[1]:6.1%}")


if __name__ == "__main__":
    main()
