"""Shared by the controller tests: hypothesis strategies (valid parameter sets, force sequences) and eq. (28)'s
bounds written as in the paper (the oracle the controllers are checked against)."""

from __future__ import annotations

import numpy as np
from hypothesis import strategies as st

from admitgym.control.params import LimiterParams

T = 0.002


@st.composite
def valid_params(draw, T: float = T) -> LimiterParams:
    """A random parameter set satisfying every condition: positivity, Jy < J < Js, eq. (32)."""
    logu = lambda lo, hi: 10 ** draw(st.floats(np.log10(lo), np.log10(hi)))  # noqa: E731
    M = logu(1e-3, 1.0)
    B = logu(1e-2, 10.0)
    K = draw(st.sampled_from([0.0, logu(1e-2, 100.0)]))
    V = logu(0.1, 3.0)
    A = logu(0.5, 40.0)
    J = logu(20.0, 5000.0)
    Jy = J * draw(st.floats(0.01, 0.95))
    Js = J * draw(st.floats(1.05, 10.0))
    P = max(A / J - T, 1e-4) * draw(st.floats(1.0, 5.0))
    H = (1.0 / P) * draw(st.floats(1.0, 200.0))
    return LimiterParams(M=M, B=B, K=K, V=V, A=A, J=J, P=P, H=H, Js=Js, Jy=Jy, T=T)


@st.composite
def force_sequences(draw, max_len: int = 10_000) -> np.ndarray:
    """Force sequences (Nm) mixing steps, ramps, sign flips and noise, built from a drawn seed."""
    n = min(max_len, draw(st.sampled_from([100, 1000, 10_000])) + draw(st.integers(0, 50)))
    seed = draw(st.integers(0, 2**32 - 1))
    scale = 10 ** draw(st.floats(-2, 3))
    kind = draw(st.sampled_from(["steps", "ramps", "flips", "noise", "mixed"]))
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    if kind == "steps":
        edges = np.sort(rng.integers(0, n, size=rng.integers(1, 8)))
        f = np.zeros(n)
        for e in edges:
            f[e:] += rng.normal() * scale
    elif kind == "ramps":
        f = np.cumsum(rng.normal(size=n)) * scale / np.sqrt(n)
    elif kind == "flips":
        period = rng.integers(2, 400)
        f = scale * np.where((k // period) % 2 == 0, 1.0, -1.0)
    elif kind == "noise":
        f = rng.normal(size=n) * scale
    else:
        f = scale * (np.sin(k * rng.uniform(0.001, 1.0)) + np.sign(np.sin(k * 0.01)) + 0.3 * rng.normal(size=n))
    return f


@st.composite
def jerk_sets(draw, base: LimiterParams) -> LimiterParams:
    """A valid set sharing ``base``'s M, B, K, V, A, P, T, with its own J, Js, Jy, H (eq. (32) for that P)."""
    logu = lambda lo, hi: 10 ** draw(st.floats(np.log10(lo), np.log10(hi)))  # noqa: E731
    j_min = base.A / (base.P + base.T)  # eq. (32): P >= A/J - T
    J = logu(j_min * 1.0001, max(j_min * 50, 5000.0))
    Jy = J * draw(st.floats(0.01, 0.95))
    Js = J * draw(st.floats(1.05, 10.0))
    H = (1.0 / base.P) * draw(st.floats(1.0, 200.0))
    return base.replace(J=J, Js=Js, Jy=Jy, H=H)


@st.composite
def valid_schedules(draw, n_sets: int | None = None, max_dwell: int = 50):
    """A Schedule of 2-3 valid sets that differ only in J, Js, Jy, H, with hysteresis levels (Nm) and a dwell."""
    from admitgym.control.schedule import Schedule

    base = draw(valid_params())
    m = draw(st.integers(2, 3)) if n_sets is None else n_sets
    sets = (base, *(draw(jerk_sets(base)) for _ in range(m - 1)))
    on, off, level = [], [], 0.0
    for _ in range(m - 1):
        lo = level + 10 ** draw(st.floats(-2, 2))
        hi = lo * draw(st.floats(1.05, 4.0))
        off.append(lo)
        on.append(hi)
        level = hi
    return Schedule(sets, threshold_on=tuple(on), threshold_off=tuple(off), dwell=draw(st.integers(0, max_dwell)))


def proj(x, lo, hi):
    """proj_[lo, hi](x), eq. (1), elementwise."""
    return np.minimum(np.maximum(x, lo), hi)


def paper_bounds(p: LimiterParams, v1, a1, variant: str = "cP"):
    """The six bounds of (28e-28j), (Vb, Vt, Ab, At, Jb, Jt), from v_{k-1}, a_{k-1}, written as in the paper."""
    T = p.T
    Vb = (-p.V - v1 - (T + p.P) * a1) / (T**2 + p.P * T)
    Vt = (p.V - v1 - (T + p.P) * a1) / (T**2 + p.P * T)
    Ab, At = (-p.A - a1) / T, (p.A - a1) / T
    if variant == "cP":
        Jb = proj((-p.H * a1 - p.Js) / (1 + p.H * T), -p.J, -p.Jy)
        Jt = proj((-p.H * a1 + p.Js) / (1 + p.H * T), p.Jy, p.J)
    else:
        Jb, Jt = np.full_like(np.asarray(v1, float), -p.J), np.full_like(np.asarray(v1, float), p.J)
    return Vb, Vt, Ab, At, Jb, Jt
