"""Which physical unknown makes cN bounce off the pole where cP holds? One factor at a time around the nominal
twin, each level over several noise seeds, both controllers (Table 1): contact losses and the 15 Hz high-pass
motor-torque std (vibration). A hypothesis test per factor, not a tuned knob: the ranges are those of
configs/twin/ensemble.yaml.

Run: ``python scripts/mechanisms.py [--seeds 0 1 2 3] [--json PATH]``
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from admitgym._version import code_version
from admitgym.control.params import LimiterParams
from admitgym.sim.metrics import evaluate_rollout
from admitgym.sim.rollout import run_scenario
from admitgym.sim.scenario import load_scenario

#: factor -> (dotted key, levels from the ensemble's range); per-joint keys set joint 0
FACTORS = {
    "dead time [s]": ("servo.dead_time", [0.004, 0.006, 0.008]),
    "PD frequency [Hz]": ("servo.pd_frequency_hz", [15.0, 25.0, 40.0]),
    "pole stiffness [N/m]": ("world.pole_stiffness", [3.0e4, 1.0e5, 5.0e5]),
    "Coulomb friction, joint 0 [Nm]": ("robot.frictionloss", [0.5, 2.0, 5.0]),
    "gear stiffness, x nominal": ("robot.gear_stiffness", [0.5, 1.0, 2.0]),
}


def _override(key: str, value: float) -> str:
    if key == "robot.frictionloss":
        return f"robot.frictionloss=[{value}, 2, 1, 0.4, 0.4, 0.4]"
    if key == "robot.gear_stiffness":
        g = [2.0e4, 2.0e4, 1.0e4, 3.0e3, 0.0, 0.0]
        return "robot.gear_stiffness=[" + ", ".join(f"{x * value:g}" for x in g) + "]"
    return f"{key}={value}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", nargs="*", type=int, default=[0, 1, 2, 3])
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args()
    params = LimiterParams.paper()
    rows = []
    print(f"{'factor':<32}{'level':>10}   {'cN losses':>16}{'cP losses':>16}{'cN vib':>9}{'cP vib':>9}")
    for name, (key, levels) in FACTORS.items():
        for level in levels:
            sc = load_scenario("contact", [_override(key, level)])
            out = {}
            for variant in ("cN", "cP"):
                ev = [evaluate_rollout(run_scenario(sc, params, variant, seed=s)) for s in args.seeds]
                out[variant] = {
                    "losses": [int(e["contact_losses"]) for e in ev],
                    "vibration": float(np.mean([e["vibration"] for e in ev])),
                }
            rows.append({"factor": name, "key": key, "level": level, **out})
            n, p = out["cN"], out["cP"]
            print(
                f"{name:<32}{level:>10g}   {','.join(map(str, n['losses'])):>16}{','.join(map(str, p['losses'])):>16}"
                f"{n['vibration']:>9.3f}{p['vibration']:>9.3f}",
                flush=True,
            )
    if args.json:
        doc = {"rows": rows, "seeds": args.seeds, "code_version": code_version()}
        with open(args.json, "w") as fh:
            json.dump(doc, fh, indent=2)


if __name__ == "__main__":
    main()
