"""A scheduled limiter: several parameter sets of eq. (28), the active one chosen each step from |f_k|.

Why a switch is safe
--------------------
Eq. (28) keeps no state of its parameters: every step recomputes the bounds (28e-28j) from (v_{k-1}, a_{k-1})
and the parameters. The region (8) that the discrete state stays in is |v + P a| <= V (28e, 28f) and |a| <= A
(28g, 28h); it depends on V, A, P and T alone, not on J, Js, Jy or H. Eq. (32) (P >= A/J - T, H >= 1/P) makes
L_k non-empty for every state in that region (eq. (29)-(31)). So if every set satisfies eq. (32) *with the
same V, A, P, T*, a switch from one set to another between two steps leaves the state where the new set's L_k
is non-empty, and q, v, a stay continuous: the step after the switch is an ordinary step of the new set
(|a_k - a_{k-1}| = T |j_k| <= T J_new). M, B, K are shared too, so the admittance eq. (28a) that the limiter
follows is one and the same across sets: only the jerk limits J, Js, Jy, H may differ.
:class:`Schedule` refuses any other difference, naming the field and the set.

The switching rule (per joint)
------------------------------
Each joint chooses its set from its own |f_k| (Nm, the controller's force units), because eq. (28) acts on each
joint independently and the joints' torque scales differ (the UR3e's base carries 54 Nm, its wrists 12 Nm): a
norm over joints would let a wrist's contact be hidden by the base's noise. Sets are ordered, set 0 is free
motion; boundary ``l`` (between set l and set l+1) has ``threshold_on[l]`` > ``threshold_off[l]`` (hysteresis).
At step k, with the joint in set s and ``ticks`` steps since its last switch:

* if ``ticks < dwell``: stay in s (a minimum dwell of ``dwell`` steps after a switch);
* else go up while s < n - 1 and |f_k| > threshold_on[s], or down while s > 0 and |f_k| < threshold_off[s - 1];
* a change resets ``ticks`` to 0, otherwise ``ticks`` grows by one (saturating at ``dwell``).

The set chosen from f_k is the one whose bounds step k uses (f_k is known at step k: causal). The start state,
:meth:`Schedule.initial_state`, is set 0 with the dwell already elapsed.

No velocity condition. What a rule could see, under Table 1 on 3 held-out contexts per scenario (``python
scripts/switching_signals.py``: |f| after each scenario's dead zone, contact 6 Nm and hand 28 Nm as in the
paper, |v| the commanded velocity, p50/p95):

* contact, in steady contact (2-4 s; the impact, near 1.65 s, is not in this window): |f| 0 / 0.44-0.73 Nm,
  |v| 0.002 / 0.004-0.005 rad/s;
* hand guiding, moving (1.25-2.5 s, 3.75-5 s): |f| 0.04 / 0.9-1.3 Nm, |v| 0.06 / 0.12-0.19 rad/s;
* hand guiding, held still (2.5-3.75 s): |f| 0.07 / 1.7 Nm, |v| 0.004 / 0.010 rad/s.

A hand that holds the arm still shows as little |v| as steady contact, so |v| cannot tell them apart and would
only add a parameter; |f| can, in these scenarios, because the hand pushes harder than the steady contact, but
an impact's |f| reaches the hand's level (docs/two-mode.md: the tuned schedule's losses come from there). The
contact's |f| is 0 half the time (inside the dead zone), which a dwell bridges. Where the levels and the dwell
sit is the tuner's choice (``optuna.schedule: two_mode``, :mod:`agents.study_space`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from admitgym.control.params import LimiterParams, Value, _normalise, _show

#: Symbols every set of a schedule must share (the region (8) and the admittance (28a) depend on them).
SHARED: tuple[str, ...] = ("M", "B", "K", "V", "A", "P", "T")
#: Symbols that may differ between sets: the acceleration-dependent jerk limits (28i, 28j).
SWITCHED: tuple[str, ...] = ("J", "Js", "Jy", "H")


def _broadcast(value: Value, n: int) -> np.ndarray:
    return np.broadcast_to(np.asarray(value, dtype=float), (n,))


@dataclass(frozen=True)
class Schedule:
    """Parameter sets of eq. (28) with a per-joint switching rule on |f| (see the module docstring).

    Args:
        sets: one or more :class:`LimiterParams`, set 0 free motion, the last the stiffest contact; they may
            differ only in J, Js, Jy, H.
        threshold_on: |f| (Nm) above which a joint goes up from set l to l + 1; for two sets a number or one
            value per joint, for n sets a sequence of n - 1 of those, increasing.
        threshold_off: |f| (Nm) below which a joint goes back down from set l + 1 to l; same shape,
            below ``threshold_on`` (hysteresis), increasing.
        dwell: steps (of T) a joint stays in a set after a switch before it may switch again.
    """

    sets: tuple[LimiterParams, ...]
    threshold_on: Any = ()
    threshold_off: Any = ()
    dwell: int = 0

    def __post_init__(self) -> None:
        sets = tuple(self.sets) if not isinstance(self.sets, LimiterParams) else (self.sets,)
        if not sets:
            raise ValueError("sets: a schedule needs at least one parameter set")
        for i, p in enumerate(sets):
            if not isinstance(p, LimiterParams):
                raise ValueError(f"sets[{i}]: must be a LimiterParams, got {type(p).__name__}")
        object.__setattr__(self, "sets", sets)
        nb = len(sets) - 1
        for name in ("threshold_on", "threshold_off"):
            object.__setattr__(self, name, self._levels(name, getattr(self, name), nb))
        if isinstance(self.dwell, (bool, np.bool_)) or int(self.dwell) != self.dwell or self.dwell < 0:
            raise ValueError(f"dwell: must be a whole number of steps >= 0, got {self.dwell!r}")
        object.__setattr__(self, "dwell", int(self.dwell))
        self.validate()

    @staticmethod
    def _levels(name: str, value: Any, nb: int) -> tuple[Value, ...]:
        if nb == 0:
            if value not in ((), [], None):
                raise ValueError(f"{name}: a schedule of one set has no thresholds, got {value!r}")
            return ()
        if isinstance(value, (int, float, np.number)) and not isinstance(value, bool):
            value = (value,)  # two sets: one number is the one level
        elif nb == 1 and isinstance(value, (list, tuple)) and len(value) > 1:
            if all(isinstance(x, (int, float, np.number)) for x in value):
                value = (value,)  # two sets: a flat list is the one level, per joint
        if not isinstance(value, (list, tuple)) or len(value) != nb:
            raise ValueError(f"{name}: needs {nb} level(s) (one per boundary between {nb + 1} sets), got {value!r}")
        return tuple(_normalise(f"{name}[{i}]", v) for i, v in enumerate(value))

    # -- validation -----------------------------------------------------------------------------
    @property
    def n_joints(self) -> int | None:
        """The joint count implied by per-joint values, or None if every value is a scalar."""
        lengths = {p.n_joints for p in self.sets} - {None}
        lengths |= {len(v) for v in (*self.threshold_on, *self.threshold_off) if isinstance(v, tuple)}
        return lengths.pop() if lengths else None  # validate() refuses differing lengths

    @property
    def T(self) -> float:
        """The controller time step, s (shared by every set)."""
        return self.sets[0].T

    def validate(self) -> None:
        """Every set valid (eq. (32) included), the shared symbols equal, thresholds in order; else ValueError."""
        lengths = {f"sets[{i}]": p.n_joints for i, p in enumerate(self.sets) if p.n_joints is not None}
        for name in ("threshold_on", "threshold_off"):
            for i, v in enumerate(getattr(self, name)):
                if isinstance(v, tuple):
                    lengths[f"{name}[{i}]"] = len(v)
        if len(set(lengths.values())) > 1:
            raise ValueError(f"per-joint values of the schedule have different lengths: {lengths}")
        n = next(iter(lengths.values()), 1)
        base = self.sets[0]
        for i, p in enumerate(self.sets):
            try:
                p.validate()
            except ValueError as exc:
                raise ValueError(f"sets[{i}]: {exc}") from None
            for s in SHARED:
                a, b = getattr(base, s), getattr(p, s)
                if s == "T":
                    same = a == b
                else:
                    same = bool(np.array_equal(_broadcast(a, n), _broadcast(b, n)))
                if not same:
                    shown = (f"{a:g}", f"{b:g}") if s == "T" else (_show(a), _show(b))
                    raise ValueError(
                        f"sets[{i}].{s}: every set must share {', '.join(SHARED)} (only {', '.join(SWITCHED)} may "
                        f"differ: the region (8) and eq. (32) rest on them), sets[0].{s}={shown[0]}, "
                        f"sets[{i}].{s}={shown[1]}"
                    )
        on = [_broadcast(v, n) for v in self.threshold_on]
        off = [_broadcast(v, n) for v in self.threshold_off]
        for name, levels in (("threshold_on", on), ("threshold_off", off)):
            for i, x in enumerate(levels):
                if not (np.isfinite(x).all() and (x >= 0).all()):
                    raise ValueError(f"{name}[{i}]: must be finite and >= 0 (Nm), got {_show(getattr(self, name)[i])}")
            for i in range(1, len(levels)):
                if not (levels[i] > levels[i - 1]).all():
                    raise ValueError(f"{name}: levels must increase from one boundary to the next, got "
                                     f"{[_show(v) for v in getattr(self, name)]}")  # fmt: skip
        for i, (a, b) in enumerate(zip(on, off)):
            if not (a > b).all():
                raise ValueError(
                    f"threshold_on[{i}] must exceed threshold_off[{i}] (hysteresis), got threshold_on[{i}]="
                    f"{_show(self.threshold_on[i])}, threshold_off[{i}]={_show(self.threshold_off[i])} (Nm)"
                )

    # -- construction helpers -----------------------------------------------------------------------
    @classmethod
    def single(cls, params: LimiterParams) -> Schedule:
        """A schedule of one set: the plain controller."""
        return cls((params,))

    def to_dict(self) -> dict[str, Any]:
        """Plain data: sets (each its :meth:`LimiterParams.to_dict`), thresholds (lists), dwell."""

        def plain(v: Value) -> Any:
            return list(v) if isinstance(v, tuple) else v

        return {
            "sets": [p.to_dict() for p in self.sets],
            "threshold_on": [plain(v) for v in self.threshold_on],
            "threshold_off": [plain(v) for v in self.threshold_off],
            "dwell": self.dwell,
        }

    def joint(self, i: int) -> Schedule:
        """The schedule of joint ``i`` alone (scalar values), as :meth:`LimiterParams.joint`."""

        def pick(levels: tuple) -> tuple:
            return tuple(v[i] if isinstance(v, tuple) else v for v in levels)

        return Schedule(tuple(p.joint(i) for p in self.sets), pick(self.threshold_on), pick(self.threshold_off),
                        self.dwell)  # fmt: skip

    @classmethod
    def from_dict(cls, data: Any) -> Schedule:
        """The inverse of :meth:`to_dict` (extra keys, such as ``set_names``, ignored); ValueError names a bad key."""
        if not isinstance(data, dict) or not isinstance(data.get("sets"), list):
            raise ValueError(f"schedule: needs a mapping with a list of 'sets', got {type(data).__name__}")
        sets = []
        for i, d in enumerate(data["sets"]):
            try:
                sets.append(LimiterParams.from_mapping(d))
            except (TypeError, ValueError) as exc:
                raise ValueError(f"schedule.sets[{i}]: {exc}") from None

        def levels(key: str) -> tuple:
            return tuple(tuple(v) if isinstance(v, list) else v for v in data.get(key, ()))

        return cls(tuple(sets), levels("threshold_on"), levels("threshold_off"), data.get("dwell", 0))

    def levels(self, n_joints: int) -> tuple[np.ndarray, np.ndarray]:
        """(threshold_on, threshold_off) as arrays of shape (n_sets - 1, n_joints), Nm."""
        n = self.n_joints
        if n is not None and n != n_joints:
            raise ValueError(f"the schedule is given for {n} joints, but the controller has {n_joints}")
        shape = (len(self.sets) - 1, n_joints)
        on = np.array([_broadcast(v, n_joints) for v in self.threshold_on], dtype=float).reshape(shape)
        off = np.array([_broadcast(v, n_joints) for v in self.threshold_off], dtype=float).reshape(shape)
        return on, off

    # -- the switching rule -------------------------------------------------------------------------
    def initial_state(self, shape: int | tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
        """(active set, ticks since the last switch) at the start: set 0, dwell elapsed; int arrays of ``shape``."""
        return np.zeros(shape, dtype=np.int64), np.full(shape, self.dwell, dtype=np.int64)

    def switch(
        self, f: Any, active: np.ndarray, ticks: np.ndarray, n_joints: int | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """The rule of the module docstring: new (active, ticks) from the force ``f`` (Nm, shape (..., n_joints))
        and the state (int arrays of the same shape). Pure: the inputs are not modified."""
        f = np.asarray(f, dtype=float)
        n = f.shape[-1] if f.ndim else 1
        if n_joints is not None and n != n_joints:
            raise ValueError(f"f has {n} joints, the schedule is used for {n_joints}")
        on, off = self.levels(n)
        return switch_arrays(np.abs(f), np.asarray(active), np.asarray(ticks), on, off, self.dwell)


def switch_arrays(
    af: np.ndarray, active: np.ndarray, ticks: np.ndarray, on: np.ndarray, off: np.ndarray, dwell: Any
) -> tuple[np.ndarray, np.ndarray]:
    """:meth:`Schedule.switch` on |f| ``af`` (shape S) with the levels ``on``, ``off`` of shape (n_sets - 1, *S)
    or broadcastable to it (e.g. (n_sets - 1, n_joints)); ``dwell`` a number or broadcastable to S."""
    nb = on.shape[0]
    new = active.copy()
    if nb:
        on = np.broadcast_to(on, (nb, *af.shape))
        off = np.broadcast_to(off, (nb, *af.shape))
        free = ticks >= dwell
        for _ in range(nb):  # at most nb levels up or down
            up = free & (new < nb)
            up &= af > np.take_along_axis(on, np.minimum(new, nb - 1)[None], 0)[0]
            down = free & (new > 0) & ~up
            down &= af < np.take_along_axis(off, np.maximum(new - 1, 0)[None], 0)[0]
            if not (up.any() or down.any()):
                break
            new = new + up - down
    changed = new != active
    return new, np.where(changed, 0, np.minimum(ticks + 1, dwell))


def switch_floats(
    af: Sequence[float],
    active: Sequence[int],
    ticks: Sequence[int],
    on: Sequence[Sequence[float]],
    off: Sequence[Sequence[float]],
    dwell: int,
) -> tuple[list[int], list[int]]:
    """:func:`switch_arrays` for one robot on Python floats (the single controller's hot path); ``on[i]`` and
    ``off[i]`` are joint i's levels. Same results as :func:`switch_arrays`."""
    new_a, new_t = [], []
    for x, s, c, lon, loff in zip(af, active, ticks, on, off):
        s0 = s
        if c >= dwell:
            nb = len(lon)
            while s < nb and x > lon[s]:
                s += 1
            if s == s0:
                while s > 0 and x < loff[s - 1]:
                    s -= 1
        new_a.append(s)
        new_t.append(0 if s != s0 else (c + 1 if c < dwell else dwell))
    return new_a, new_t
