"""A plain per-joint transcription of eq. (28a-m), line by line, with the position history.

It is the oracle the optimised controllers are tested against and the reference of the speed benchmark;
do not use it in loops that matter.
"""

from __future__ import annotations

import numpy as np

from admitgym.control.params import LimiterParams


def _proj(x: float, lo: float, hi: float) -> float:
    """proj_[lo, hi](x), eq. (1)."""
    return hi if hi < x else (lo if x < lo else x)


class ReferenceController:
    """Eq. (28) written as in the paper, one joint at a time; same API as ``AdmittanceController``."""

    def __init__(self, params: LimiterParams, variant: str = "cP", n_joints: int = 1) -> None:
        self.p = params.arrays(n_joints)
        self.variant = variant
        self.n = n_joints
        self.reset(np.zeros(n_joints), np.zeros(n_joints))

    def reset(self, q0, pd0) -> None:
        q0 = np.asarray(q0, float)
        pd0 = np.asarray(pd0, float)
        self.q = [[float(q0[i])] * 3 for i in range(self.n)]  # q_{k-1}, q_{k-2}, q_{k-3}
        self.pd = [[float(pd0[i])] * 2 for i in range(self.n)]  # p_{d,k-1}, p_{d,k-2}
        self.v = np.zeros(self.n)
        self.a = np.zeros(self.n)
        self.j = np.zeros(self.n)

    def step(self, f, pd) -> np.ndarray:
        p, T = self.p, self.p["T"]
        out = np.empty(self.n)
        for i in range(self.n):
            M, B, K, V, A = p["M"][i], p["B"][i], p["K"][i], p["V"][i], p["A"][i]
            J, P, H, Js, Jy = p["J"][i], p["P"][i], p["H"][i], p["Js"][i], p["Jy"][i]
            q1, q2, q3 = self.q[i]
            pd1, pd2 = self.pd[i]
            fk, pdk = float(f[i]), float(pd[i])
            D = M + B * T + K * T**2
            qs = pdk + (2 * M + B * T) * (q1 - pd1) / D - (M * (q2 - pd2) - T**2 * fk) / D  # (28a)
            js = (qs - 3 * q1 + 3 * q2 - q3) / T**3  # (28b)
            if self.variant == "linear":
                q = qs
            else:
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
                lo, hi = max(Vb, Ab, Jb), min(Vt, At, Jt)  # (28k)
                j = _proj(js, lo, hi)  # (28l)
                q = 3 * q1 - 3 * q2 + q3 + T**3 * j  # (28m)
            self.v[i] = (q - q1) / T
            self.a[i] = (q - 2 * q1 + q2) / T**2
            self.j[i] = (q - 3 * q1 + 3 * q2 - q3) / T**3
            self.q[i] = [q, q1, q2]
            self.pd[i] = [pdk, pd1]
            out[i] = q
        return out

    @property
    def velocity(self) -> np.ndarray:
        return self.v.copy()

    @property
    def acceleration(self) -> np.ndarray:
        return self.a.copy()

    @property
    def jerk(self) -> np.ndarray:
        return self.j.copy()
