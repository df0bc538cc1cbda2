"""Microseconds per controller step: the single form (1 and 6 joints), the batch form (1024 robots x 6
joints, per robot), and the line-by-line per-joint Python loop of eq. (28) as the reference.

Run: python benchmarks/bench_controller.py [--repeat N]
Goals (issue 2): a 6-joint single step <= 10 us; <= 0.5 us per 6-joint robot in the batch.
"""

from __future__ import annotations

import argparse
import platform
import timeit

import numpy as np

from admitgym.control import AdmittanceController, BatchAdmittanceController, LimiterParams
from admitgym.control.reference import ReferenceController


def per_call_us(fn, number: int, repeat: int) -> float:
    """Best of ``repeat`` runs of ``number`` calls, in microseconds per call."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5, help="timing repeats; the best is reported")
    args = ap.parse_args()
    p = LimiterParams.paper()
    rng = np.random.default_rng(0)
    rows = []
    for variant in ("cP", "cN"):
        for n in (1, 6):
            f, pd = rng.normal(0, 20, n), np.zeros(n)
            c = AdmittanceController(p, variant, n)
            r = ReferenceController(p, variant, n)
            ours = per_call_us(lambda c=c, f=f, pd=pd: c.step(f, pd), 20000, args.repeat)
            ref = per_call_us(lambda r=r, f=f, pd=pd: r.step(f, pd), 4000, args.repeat)
            rows.append((f"{variant} single, {n} joint(s)", ours, ref))
        b = BatchAdmittanceController(p, variant, 6, 1024)
        fb, pdb = rng.normal(0, 20, (1024, 6)), np.zeros((1024, 6))
        batch = per_call_us(lambda b=b, fb=fb, pdb=pdb: b.step(fb, pdb), 300, args.repeat) / 1024
        r6 = ReferenceController(p, variant, 6)
        f6 = rng.normal(0, 20, 6)
        ref6 = per_call_us(lambda r6=r6, f6=f6: r6.step(f6, np.zeros(6)), 4000, args.repeat)
        rows.append((f"{variant} batch 1024 x 6, per robot", batch, ref6))
    where = f"{platform.machine()} / Python {platform.python_version()}, numpy {np.__version__}"
    print(f"admitgym controller benchmark on {where}")
    print(f"{'case':34s} {'admitgym us':>12s} {'reference us':>13s} {'speed-up':>9s}")
    for name, ours, ref in rows:
        print(f"{name:34s} {ours:12.3f} {ref:13.3f} {ref / ours:8.1f}x")
    single6 = max(o for n, o, _ in rows if "single, 6" in n)
    batch6 = max(o for n, o, _ in rows if "batch" in n)
    print(f"goal: 6-joint single step <= 10 us: {single6:.2f} us -> {'met' if single6 <= 10 else 'MISSED'}")
    print(f"goal: batch <= 0.5 us per 6-joint robot: {batch6:.3f} us -> {'met' if batch6 <= 0.5 else 'MISSED'}")


if __name__ == "__main__":
    main()
