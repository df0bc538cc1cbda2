"""B arms in one MuJoCo model against B models: the raw physics per arm and tick.

The contact scene's MJCF (pole, two-mass joints) attached B times into one ``MjSpec`` (3 m apart), with a dense
or a sparse (``auto``) constraint Jacobian, against B separate models as the twin builds them (dense); servo
targets 0, 500 ticks of 4 physics steps, best of 3, one core. Also whether arm 0's trajectory in the one model
equals the single model's. The answer to issue 14's "B mj_step calls or one model holding B arms": see
``docs/batch.md``.

    python benchmarks/bench_one_model.py [--sizes 8 32]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import mujoco
import numpy as np

from admitgym.sim.model import build_mjcf


def one_model(xml: str, b: int, jacobian: mujoco.mjtJacobian) -> mujoco.MjModel:
    base = mujoco.MjSpec.from_string(xml)
    parent = mujoco.MjSpec()
    parent.option.timestep = base.option.timestep
    parent.option.integrator = base.option.integrator
    parent.option.jacobian = jacobian
    for i in range(b):
        frame = parent.worldbody.add_frame(pos=[3.0 * i, 0, 0])
        parent.attach(mujoco.MjSpec.from_string(xml), prefix=f"r{i}_", frame=frame)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the child's jacobian option gives way to the parent's
        return parent.compile()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="*", default=[8, 32])
    ap.add_argument("--ticks", type=int, default=500)
    args = ap.parse_args()
    xml = build_mjcf(pole=True, gear_stiffness=[2e4, 2e4, 1e4, 3e3, 3e3, 3e3])
    n = args.ticks
    print(f"mujoco {mujoco.__version__}; load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    print(f"{'B':>4}{'Jacobian':>10}{'one model [us/arm-tick]':>25}{'B models':>10}{'ratio':>7}{'arm 0 equal':>13}")
    for b in args.sizes:
        for name, jac in (("dense", mujoco.mjtJacobian.mjJAC_DENSE), ("auto", mujoco.mjtJacobian.mjJAC_AUTO)):
            big = one_model(xml, b, jac)
            dbig = mujoco.MjData(big)
            models = [mujoco.MjModel.from_xml_string(xml) for _ in range(b)]
            datas = [mujoco.MjData(m) for m in models]
            t_one = t_many = np.inf
            for _ in range(3):
                mujoco.mj_resetData(big, dbig)
                t0 = time.perf_counter()
                for _ in range(n):
                    mujoco.mj_step(big, dbig, 4)
                t_one = min(t_one, time.perf_counter() - t0)
                for m, d in zip(models, datas):
                    mujoco.mj_resetData(m, d)
                t0 = time.perf_counter()
                for _ in range(n):
                    for m, d in zip(models, datas):
                        mujoco.mj_step(m, d, 4)
                t_many = min(t_many, time.perf_counter() - t0)
            same = np.array_equal(dbig.qpos[: models[0].nq], datas[0].qpos)
            print(
                f"{b:>4}{name:>10}{t_one / n / b * 1e6:>25.1f}{t_many / n / b * 1e6:>10.1f}{t_one / t_many:>7.2f}"
                f"{'yes' if same else 'no':>13}"
            )


if __name__ == "__main__":
    main()
