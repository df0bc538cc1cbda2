"""Parameters of the admittance controller with the jerk limiter (paper, Table 1 and eq. (32)).

Symbols follow the paper. Joint-space units (the paper writes N for Nm and m for rad):

========  ===========================================  ================
symbol    meaning                                      unit
========  ===========================================  ================
``M``     virtual inertia                              kg m^2 (Nm s^2/rad)
``B``     virtual viscosity                            Nm s/rad
``K``     virtual stiffness                            Nm/rad
``V``     velocity limit                               rad/s
``A``     acceleration limit                           rad/s^2
``J``     jerk limit                                   rad/s^3
``P``     time constant of the velocity limit          s
``H``     slope of the acceleration-dependent limit    1/s
``Js``    intercept of the jerk limit                  rad/s^3
``Jy``    jerk limit at high acceleration              rad/s^3
``T``     controller time step                         s
========  ===========================================  ================
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any, Union

import numpy as np

Value = Union[float, tuple[float, ...]]  # noqa: UP007 (runtime alias on Python 3.10)

#: Names of the per-joint symbols, in the order of the paper's Table 1.
SYMBOLS: tuple[str, ...] = ("M", "B", "K", "V", "A", "J", "P", "H", "Js", "Jy")

#: Units of every symbol, for messages and files.
UNITS: dict[str, str] = {
    "M": "kg m^2",
    "B": "Nm s/rad",
    "K": "Nm/rad",
    "V": "rad/s",
    "A": "rad/s^2",
    "J": "rad/s^3",
    "P": "s",
    "H": "1/s",
    "Js": "rad/s^3",
    "Jy": "rad/s^3",
    "T": "s",
}


def _normalise(name: str, value: Any) -> Value:
    """A scalar becomes a float, a sequence a tuple of floats; anything else is a ValueError."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be a number or one number per joint, got {value!r}")
    if isinstance(value, (int, float, np.integer, np.floating)):
        return float(value)
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or one number per joint, got {value!r}") from None
    if arr.ndim == 0:
        return float(arr)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a number or a flat list of one number per joint, got {value!r}")
    return tuple(float(x) for x in arr)


@dataclass(frozen=True)
class LimiterParams:
    """One parameter set of the controller eq. (28); each symbol is a scalar or one value per joint.

    Construction validates (see :meth:`validate`) and raises ``ValueError`` naming the violated
    condition and the values. ``K`` may be zero (the paper's Experiment III uses K = 0).
    """

    M: Value = 0.0625
    B: Value = 0.5
    K: Value = 1.0
    V: Value = 1.5
    A: Value = 5.0
    J: Value = 300.0
    P: Value = 0.015
    H: Value = 3000.0
    Js: Value = 500.0
    Jy: Value = 30.0
    T: float = 0.002

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _normalise(f.name, getattr(self, f.name)))
        if isinstance(self.T, tuple):
            raise ValueError(f"T is the controller time step and must be one number, got {self.T!r}")
        self.validate()

    # -- construction helpers -------------------------------------------------------------------
    @classmethod
    def paper(cls, T: float = 0.002) -> LimiterParams:
        """The paper's Table 1 (M = B^2 / 4K = 0.0625), with time step ``T`` (default 0.002 s)."""
        return cls(T=T)

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> LimiterParams:
        """Build from a mapping of symbol -> value; unknown keys are an error naming them."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown limiter parameter(s) {unknown}; known: {sorted(known)}")
        return cls(**dict(data))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (floats and lists) for YAML or JSON."""
        return {f.name: (list(v) if isinstance(v := getattr(self, f.name), tuple) else v) for f in fields(self)}

    def replace(self, **changes: Any) -> LimiterParams:
        """A copy with some symbols changed (validated again)."""
        return replace(self, **changes)

    # -- per-joint view ---------------------------------------------------------------------------
    @property
    def n_joints(self) -> int | None:
        """The joint count implied by per-joint values, or None if every symbol is a scalar."""
        lengths = {len(v) for v in (getattr(self, s) for s in SYMBOLS) if isinstance(v, tuple)}
        if not lengths:
            return None
        return lengths.pop()

    def arrays(self, n_joints: int) -> dict[str, np.ndarray]:
        """Every symbol as a float array of shape (n_joints,); T stays a float under key "T"."""
        n = self.n_joints
        if n is not None and n != n_joints:
            raise ValueError(f"parameters are given for {n} joints, but the controller has {n_joints}")
        out: dict[str, Any] = {s: np.broadcast_to(np.asarray(getattr(self, s)), (n_joints,)).copy() for s in SYMBOLS}
        out["T"] = float(self.T)
        return out

    def joint(self, i: int) -> LimiterParams:
        """The scalar parameter set of joint ``i``."""
        n = self.n_joints
        if n is None:
            return self
        if not 0 <= i < n:
            raise ValueError(f"joint index {i} out of range for {n} joints")
        return replace(self, **{s: (v[i] if isinstance(v := getattr(self, s), tuple) else v) for s in SYMBOLS})

    # -- validation -------------------------------------------------------------------------------
    def validate(self) -> None:
        """Check every condition of the paper; raise ``ValueError`` naming the first one violated."""
        lengths = {s: len(v) for s in SYMBOLS if isinstance(v := getattr(self, s), tuple)}
        if len(set(lengths.values())) > 1:
            raise ValueError(f"per-joint parameters have different lengths: {lengths}")
        n = next(iter(lengths.values()), 1)
        T = self.T
        if not (math.isfinite(T) and T > 0):
            raise ValueError(f"T must be positive and finite (s), got T={T!r}")
        arr = {s: np.broadcast_to(np.asarray(getattr(self, s), dtype=float), (n,)) for s in SYMBOLS}
        for s in SYMBOLS:
            bad = ~np.isfinite(arr[s])
            if bad.any():
                raise ValueError(f"{s} must be finite, got {s}={_show(getattr(self, s))}")
        for s in SYMBOLS:
            if s == "K":
                if (arr[s] < 0).any():
                    raise ValueError(f"K must be >= 0 ({UNITS['K']}), got K={_show(self.K)}")
            elif (arr[s] <= 0).any():
                raise ValueError(f"{s} must be positive ({UNITS[s]}), got {s}={_show(getattr(self, s))}")
        J, Js, Jy, A, P, H = arr["J"], arr["Js"], arr["Jy"], arr["A"], arr["P"], arr["H"]
        for i in range(n):
            where = f" (joint {i})" if n > 1 else ""
            if not Jy[i] < J[i]:
                raise ValueError(f"Jy < J < Js violated: Jy={Jy[i]:g} >= J={J[i]:g}{where}")
            if not J[i] < Js[i]:
                raise ValueError(f"Jy < J < Js violated: J={J[i]:g} >= Js={Js[i]:g}{where}")
            p_min = A[i] / J[i] - T
            if not P[i] >= p_min:
                raise ValueError(
                    f"eq. (32) violated: P >= A/J - T needs P >= {p_min:.6g} s, got P={P[i]:g} "
                    f"(A={A[i]:g}, J={J[i]:g}, T={T:g}){where}"
                )
            if not H[i] >= 1.0 / P[i]:
                raise ValueError(
                    f"eq. (32) violated: H >= 1/P needs H >= {1.0 / P[i]:.6g} 1/s, got H={H[i]:g} (P={P[i]:g}){where}"
                )


def _show(v: Value) -> str:
    return f"{v:g}" if isinstance(v, float) else "[" + ", ".join(f"{x:g}" for x in v) + "]"


def stack_params(params: LimiterParams | Sequence[LimiterParams], batch: int, n_joints: int) -> dict[str, Any]:
    """Symbol -> array of shape (batch, n_joints) from one parameter set or one per robot.

    All sets must share the time step ``T``, returned as a float under key "T".
    """
    plist = [params] * batch if isinstance(params, LimiterParams) else list(params)
    if len(plist) != batch:
        raise ValueError(f"got {len(plist)} parameter sets for a batch of {batch} robots")
    Ts = {p.T for p in plist}
    if len(Ts) != 1:
        raise ValueError(f"all robots of a batch must share the time step T, got {sorted(Ts)}")
    per = [p.arrays(n_joints) for p in plist]
    out: dict[str, Any] = {s: np.stack([d[s] for d in per]) for s in SYMBOLS}
    out["T"] = Ts.pop()
    return out
