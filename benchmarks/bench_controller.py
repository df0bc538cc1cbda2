"""Microseconds per controller step: the single form (1 and 6 joints), the batch form (1024 robots x 6
joints, per robot), the line-by-line reference (admitgym/control/reference.py), and a plain scalar loop of
eq. (28) over Python floats, the yardstick of the single form; and the same controller with a two-set
:class:`~admitgym.control.schedule.Schedule` (its switching rule each step), single and batch, against the plain one.

Every case is timed in interleaved repetitions (one run of each case per round, so a busy machine slows all of
them alike) and the best of N rounds is reported. The single form gets numpy arrays, as in the twin and the
runner (its conversions are counted); the scalar loop gets lists of floats (it converts nothing).

Run: python benchmarks/bench_controller.py [--repeat N]
Goals: a 6-joint single step <= 10 us (issue 2) and <= 0.5x the scalar loop (issue 14); <= 0.5 us per
6-joint robot in the batch.
"""

from __future__ import annotations

import argparse
import platform
import timeit

import numpy as np

from admitgym.control import AdmittanceController, BatchAdmittanceController, LimiterParams
from admitgym.control.reference import ReferenceController
from admitgym.control.schedule import Schedule


def _proj(x: float, lo: float, hi: float) -> float:
    return hi if hi < x else (lo if x < lo else x)


class ScalarLoop:
    """Eq. (28a-m) as written in the paper, one joint at a time, every quantity a Python float."""

    def __init__(self, params: LimiterParams, variant: str = "cP", n_joints: int = 1) -> None:
        a = params.arrays(n_joints)
        self.T = float(a["T"])
        names = ("M", "B", "K", "V", "A", "J", "P", "H", "Js", "Jy")
        self.p = [tuple(float(a[s][i]) for s in names) for i in range(n_joints)]
        self.variant, self.n = variant, n_joints
        self.q = [[0.0] * 3 for _ in range(n_joints)]  # q_{k-1}, q_{k-2}, q_{k-3}
        self.pd = [[0.0] * 2 for _ in range(n_joints)]  # p_{d,k-1}, p_{d,k-2}

    def step(self, f: list[float], pd: list[float]) -> list[float]:
        T, out = self.T, []
        for i in range(self.n):
            M, B, K, V, A, J, P, H, Js, Jy = self.p[i]
            q1, q2, q3 = self.q[i]
            pd1, pd2 = self.pd[i]
            fk, pdk = f[i], pd[i]
            D = M + B * T + K * T**2
            qs = pdk + (2 * M + B * T) * (q1 - pd1) / D - (M * (q2 - pd2) - T**2 * fk) / D  # (28a)
            js = (qs - 3 * q1 + 3 * q2 - q3) / T**3  # (28b)
            a1 = (q1 - 2 * q2 + q3) / T**2  # (28c)
            v1 = (q1 - q2) / T  # (28d)
            Vb = (-V - v1 - (T + P) * a1) / (T**2 + P * T)  # (28e)
            Vt = (V - v1 - (T + P) * a1) / (T**2 + P * T)  # (28f)
            Ab = (-A - a1) / T  # (28g)
            At = (A - a1) / T  # (28h)
            if self.variant == "cP":
                Jb = _proj((-H * a1 - Js) / (1 + H * T), -J, -Jy)  # (28i)
                Jt = _proj((-H * a1 + Js) / (1 + H * T), Jy, J)  # (28j)
            else:
                Jb, Jt = -J, J
            j = _proj(js, max(Vb, Ab, Jb), min(Vt, At, Jt))  # (28k, 28l)
            q = 3 * q1 - 3 * q2 + q3 + T**3 * j  # (28m)
            self.q[i] = [q, q1, q2]
            self.pd[i] = [pdk, pd1]
            out.append(q)
        return out


def time_interleaved(cases: dict[str, tuple], rounds: int) -> dict[str, float]:
    """Best over ``rounds`` interleaved rounds of each case's (fn, calls per run), in microseconds per call."""
    best = dict.fromkeys(cases, float("inf"))
    for _ in range(rounds):
        for name, (fn, number) in cases.items():
            best[name] = min(best[name], timeit.timeit(fn, number=number) / number * 1e6)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=7, help="interleaved rounds; the best of each case is reported")
    args = ap.parse_args()
    p = LimiterParams.paper()
    rng = np.random.default_rng(0)
    cases: dict[str, tuple] = {}
    for variant in ("cP", "cN"):
        for n in (1, 6):
            f, pd = rng.normal(0, 20, n), np.zeros(n)
            fl, pdl = f.tolist(), pd.tolist()
            c, r, s = AdmittanceController(p, variant, n), ReferenceController(p, variant, n), ScalarLoop(p, variant, n)
            check_c, check_s = AdmittanceController(p, variant, n), ScalarLoop(p, variant, n)
            for _ in range(200):  # the yardstick computes the same thing (to rounding: eq. (28m) as written)
                assert np.allclose(check_c.step(f, pd), check_s.step(fl, pdl), rtol=1e-9, atol=1e-12)
            cases[f"{variant} single {n}"] = (lambda c=c, f=f, pd=pd: c.step(f, pd), 20000)
            cases[f"{variant} scalar {n}"] = (lambda s=s, fl=fl, pdl=pdl: s.step(fl, pdl), 20000)
            cases[f"{variant} reference {n}"] = (lambda r=r, f=f, pd=pd: r.step(f, pd), 4000)
        b = BatchAdmittanceController(p, variant, 6, 1024)
        fb, pdb = rng.normal(0, 20, (1024, 6)), np.zeros((1024, 6))
        cases[f"{variant} batch"] = (lambda b=b, fb=fb, pdb=pdb: b.step(fb, pdb), 300)
    # a two-set schedule, forces on both sides of the levels (joints in different sets: a mixed combination)
    sched = Schedule((p.replace(J=1000.0, Js=2000.0, Jy=100.0, H=200.0), p), threshold_on=0.5, threshold_off=0.2,
                     dwell=50)  # fmt: skip
    f6, pd6 = np.array([0.0, 1.0, 0.1, 3.0, 0.0, 0.6]), np.zeros(6)
    cs = AdmittanceController(sched, "cP", 6)
    cases["cP schedule 6"] = (lambda c=cs, f=f6, pd=pd6: c.step(f, pd), 20000)
    cp = AdmittanceController(p, "cP", 6)
    cases["cP plain 6"] = (lambda c=cp, f=f6, pd=pd6: c.step(f, pd), 20000)
    bs = BatchAdmittanceController(sched, "cP", 6, 1024)
    fb6 = np.abs(rng.normal(0, 0.5, (1024, 6)))
    bp, pdb6 = BatchAdmittanceController(p, "cP", 6, 1024), np.zeros((1024, 6))
    cases["cP schedule batch"] = (lambda b=bs, fb=fb6, pdb=pdb6: b.step(fb, pdb), 300)
    cases["cP plain batch"] = (lambda b=bp, fb=fb6, pdb=pdb6: b.step(fb, pdb), 300)
    us = time_interleaved(cases, args.repeat)
    for variant in ("cP", "cN"):
        us[f"{variant} batch"] /= 1024  # per robot
    us["cP schedule batch"] /= 1024
    us["cP plain batch"] /= 1024

    where = f"{platform.machine()} / Python {platform.python_version()}, numpy {np.__version__}"
    print(f"admitgym controller benchmark on {where}; best of {args.repeat} interleaved rounds")
    print(f"{'case':30s} {'admitgym us':>12s} {'scalar loop us':>15s} {'ratio':>7s} {'reference us':>13s}")
    ratios = []
    for variant in ("cP", "cN"):
        for n in (1, 6):
            ours, scalar, ref = (us[f"{variant} {k} {n}"] for k in ("single", "scalar", "reference"))
            ratios.append((n, ours / scalar))
            print(
                f"{f'{variant} single, {n} joint(s)':30s} {ours:12.3f} {scalar:15.3f} {ours / scalar:6.2f}x {ref:13.3f}"
            )
        batch, scalar6 = us[f"{variant} batch"], us[f"{variant} scalar 6"]
        print(f"{f'{variant} batch 1024 x 6, per robot':30s} {batch:12.3f} {scalar6:15.3f} {batch / scalar6:6.2f}x")
    ours, plain = us["cP schedule 6"], us["cP plain 6"]
    print(f"{'cP schedule, 6 joints':30s} {ours:12.3f} {'plain':>15s} {plain:6.3f}  ratio {ours / plain:.2f}x")
    ours, plain = us["cP schedule batch"], us["cP plain batch"]
    print(f"{'cP schedule batch, per robot':30s} {ours:12.3f} {'plain':>15s} {plain:6.3f}  ratio {ours / plain:.2f}x")
    single6 = max(us[f"{v} single 6"] for v in ("cP", "cN"))
    ratio6 = max(r for n, r in ratios if n == 6)
    batch6 = max(us[f"{v} batch"] for v in ("cP", "cN"))
    print(f"goal: 6-joint single step <= 10 us: {single6:.2f} us -> {'met' if single6 <= 10 else 'MISSED'}")
    print(f"goal: 6-joint single step <= 0.5x the scalar loop: {ratio6:.2f}x -> {'met' if ratio6 <= 0.5 else 'MISSED'}")
    print(f"goal: batch <= 0.5 us per 6-joint robot: {batch6:.3f} us -> {'met' if batch6 <= 0.5 else 'MISSED'}")


if __name__ == "__main__":
    main()
