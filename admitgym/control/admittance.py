"""The admittance controller with the jerk limiter, eq. (28a-m) of the paper, in three variants.

``cP``
    eq. (28) exactly: velocity limit with time constant P (28e, 28f), acceleration limit (28g, 28h) and the
    acceleration-dependent jerk limits (28i, 28j).
``cN``
    the same with the simple jerk limiter J = [-J, J]: (28i, 28j) replaced by -J and J.
``linear``
    eq. (17) alone: q_k = q*_k, no limits (the conventional admittance controller, eq. (5)).

The state is kept as (q_{k-1}, v_{k-1}, a_{k-1}) and the proxy errors e_{k-1} = q_{k-1} - p_{d,k-1},
e_{k-2}; (28m) is applied as a_k = a_{k-1} + T j_k, v_k = v_{k-1} + T a_k, q_k = q_{k-1} + T v_k, which is
(28m) rearranged (3 q_{k-1} - 3 q_{k-2} + q_{k-3} = q_{k-1} + T v_{k-1} + T^2 a_{k-1}). It makes the
reported v_k, a_k, j_k the exact quantities the bounds were applied to, so the limits hold to rounding.

Two forms give bit-identical numbers: :class:`AdmittanceController` (one robot, Python floats: a few
microseconds for six joints, where numpy's per-call overhead would dominate) and
:class:`BatchAdmittanceController` (arrays of shape (batch, n_joints), numpy).

The single form's step is the per-joint body :data:`_JOINT_STEP` written out once per joint (the source is
generated once per (variant, n_joints) and cached; each controller binds its own coefficients as closure
variables), with the state one flat tuple of floats: no loop, no per-joint lists, one tuple built per step.
That halves the time of a plain per-joint loop over floats (``benchmarks/bench_controller.py``).

Either form takes a :class:`~admitgym.control.schedule.Schedule` where it takes a :class:`LimiterParams`: each
step first picks every joint's active set from |f_k| (the schedule's rule), then applies eq. (28) with that
set's jerk limits. Only the coefficients of (28i, 28j) (or cN's J) differ between sets; the state
(q, e, v, a) is never touched by a switch. The single form compiles one step per combination of active sets
met so far (cached per controller); with identical sets the numbers are those of the plain controller, bit
for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from admitgym.control.params import LimiterParams, stack_params
from admitgym.control.schedule import Schedule, switch_arrays, switch_floats

#: The most compiled single-controller steps kept, one per combination of active sets (least recently
#: built dropped first): a 2-set schedule on 6 joints has 64 combinations.
MAX_COMPILED_STEPS = 256

VARIANTS: tuple[str, ...] = ("cP", "cN", "linear")

#: What a controller takes: one parameter set, or a schedule of sets.
Params = LimiterParams | Schedule

# Order of the per-joint coefficients in the scalar form.
_COEFF_NAMES = (
    "C1", "C2", "C3", "Vd", "nVd", "kv", "ka", "Ad", "nAd", "hk", "jsk", "J", "nJ", "Jy", "nJy",
)  # fmt: skip


_F64 = np.dtype(np.float64)

#: One joint i of eq. (28) on Python floats: inputs f{i}, p{i} (f_k, p_d,k); state q{i}, e{i}, d{i}, v{i}, a{i}
#: (q_{k-1}, e_{k-1}, e_{k-2}, v_{k-1}, a_{k-1}); the joint's coefficients C1_{i}, ... (see coefficients());
#: outputs Q{i}, V{i}, A{i}, J{i} (q_k, v_k, a_k, j_k). ``check`` sums the unlimited jerks (non-finite input).
_JOINT_STEP = """\
        # joint {i}; (28a, 28b): the unlimited jerk j*_k
        j = (p{i} - q{i}) * iT3 + C1_{i} * e{i} - C2_{i} * d{i} + C3_{i} * f{i} - v{i} * iT2 - a{i} * iT
        check += j
"""
_JOINT_LIMITS = """\
        w = v{i} * kv_{i} + a{i} * ka_{i}  # (28e, 28f): V̄_b = -Vd - w, V̄_t = Vd - w
        aa = a{i} * iT  # (28g, 28h): Ā_b = -Ad - aa, Ā_t = Ad - aa
"""
_JOINT_CP = """\
        jr = a{i} * hk_{i}  # (28i, 28j): J̄_b = proj_[-J, -Jy](-jr - jsk), J̄_t = proj_[Jy, J](jsk - jr)
        jb = -jr - jsk_{i}
        jb = nJ_{i} if nJ_{i} > jb else jb
        jb = nJy_{i} if nJy_{i} < jb else jb
        jt = jsk_{i} - jr
        jt = Jy_{i} if Jy_{i} > jt else jt
        jt = J_{i} if J_{i} < jt else jt
"""
_JOINT_CN = """\
        jb, jt = nJ_{i}, J_{i}  # cN: J̄_b = -J, J̄_t = J
"""
_JOINT_PROJECT = """\
        lo = nVd_{i} - w  # (28k): lo = max(V̄_b, Ā_b, J̄_b), hi = min(V̄_t, Ā_t, J̄_t)
        x = nAd_{i} - aa
        lo = x if x > lo else lo
        lo = jb if jb > lo else lo
        hi = Vd_{i} - w
        x = Ad_{i} - aa
        hi = x if x < hi else hi
        hi = jt if jt < hi else hi
        j = hi if hi < j else j  # (28l): j_k = proj_[lo, hi](j*_k)
        j = lo if lo > j else j
"""
_JOINT_INTEGRATE = """\
        A{i} = a{i} + j * T  # (28m), rearranged
        V{i} = v{i} + A{i} * T
        Q{i} = q{i} + V{i} * T
        J{i} = j
"""

_STEP_FACTORIES: dict[tuple[str, int], Callable[..., Callable]] = {}


def _step_factory(variant: str, n: int) -> Callable[..., Callable]:
    """``make(T, iT, iT2, iT3, coef) -> step(fl, pl, state)`` for ``n`` joints, compiled once and cached.

    ``coef`` is one tuple of :data:`_COEFF_NAMES` per joint; ``state`` and the returned new state are flat
    tuples (q_k, e_k, e_{k-1}, v_k, a_k, j_k, each n long); ``step`` returns None if an input is not finite.
    """
    key = (variant, n)
    if key not in _STEP_FACTORIES:
        body = _JOINT_STEP
        if variant != "linear":
            body += _JOINT_LIMITS + (_JOINT_CP if variant == "cP" else _JOINT_CN) + _JOINT_PROJECT
        body += _JOINT_INTEGRATE

        def names(*prefixes: str) -> str:
            return ", ".join(f"{p}{i}" for p in prefixes for i in range(n)) + ","

        coef = ", ".join("(" + ", ".join(f"{c}_{i}" for c in _COEFF_NAMES) + ",)" for i in range(n))
        src = [
            "def make(T, iT, iT2, iT3, coef):",
            f"    ({coef},) = coef",
            "    def step(fl, pl, state):",
            f"        {names('f')} = fl",
            f"        {names('p')} = pl",
            f"        {names('q', 'e', 'd', 'v', 'a', '_')} = state",
            "        check = 0.0",
            *(body.format(i=i) for i in range(n)),
            "        if not isfinite(check):",
            "            return None",
            f"        return ({names('Q')} {', '.join(f'Q{i} - p{i}' for i in range(n))}, {names('e', 'V', 'A', 'J')})",
            "    return step",
        ]
        namespace: dict[str, Any] = {"isfinite": math.isfinite}
        exec(compile("\n".join(src), f"<eq. (28), {variant}, {n} joints>", "exec"), namespace)
        _STEP_FACTORIES[key] = namespace["make"]
    return _STEP_FACTORIES[key]


def _check_variant(variant: str) -> str:
    if variant not in VARIANTS:
        raise ValueError(f"variant must be one of {list(VARIANTS)}, got {variant!r}")
    return variant


def coefficients(p: dict[str, Any]) -> dict[str, Any]:
    """Per-joint constants of eq. (28), from arrays of the symbols (any common shape) and the float T.

    Returns C1, C2, C3 (eq. 28a/28b divided by T^3), the velocity bounds Vd = V/(T^2 + PT) and the
    slopes kv, ka of (28e, 28f), Ad = A/T of (28g, 28h), hk = H/(1+HT) and jsk = Js/(1+HT) of (28i, 28j),
    the jerk bounds J, Jy, their negatives, and the scalars iT = 1/T, iT2, iT3, T.
    """
    T = p["T"]
    M, B, K, V, A, P, H = (np.asarray(p[s], dtype=float) for s in ("M", "B", "K", "V", "A", "P", "H"))
    iT3 = 1.0 / T**3
    D = M + B * T + K * T * T
    den = T * T + P * T
    c = {
        "C1": (2.0 * M + B * T) / D * iT3,
        "C2": M / D * iT3,
        "C3": T * T / D * iT3,
        "Vd": V / den,
        "kv": 1.0 / den,
        "ka": (T + P) / den,
        "Ad": A / T,
        "hk": H / (1.0 + H * T),
        "jsk": np.asarray(p["Js"], dtype=float) / (1.0 + H * T),
        "J": np.asarray(p["J"], dtype=float) * 1.0,
        "Jy": np.asarray(p["Jy"], dtype=float) * 1.0,
    }
    c["nVd"], c["nAd"], c["nJ"], c["nJy"] = -c["Vd"], -c["Ad"], -c["J"], -c["Jy"]
    c.update(T=float(T), iT=1.0 / T, iT2=1.0 / T**2, iT3=iT3)
    return c


def _as_joint_vector(x: Any, n: int, name: str) -> list[float]:
    if type(x) is np.ndarray and x.shape == (n,) and x.dtype == np.float64:
        return x.tolist()
    arr = np.asarray(x, dtype=float)
    if arr.shape != (n,):
        if arr.ndim == 0 and n == 1:
            return [float(arr)]
        raise ValueError(f"{name} must have shape ({n},) (one value per joint), got shape {arr.shape}")
    return arr.tolist()


class AdmittanceController:
    """Eq. (28) for one robot with ``n_joints`` independent joints.

    Args:
        params: the limiter parameters (scalars or one value per joint).
        variant: ``"cP"``, ``"cN"`` or ``"linear"`` (see the module docstring).
        n_joints: number of joints the controller drives.

    Call :meth:`reset` with the arm at rest, then :meth:`step` once per time step T with the force
    f_k (Nm) and the desired position p_d,k (rad); it returns the position command q_k (rad). The command
    sent to a speedJ servo is ``velocity`` = (q_k - q_{k-1}) / T.
    """

    def __init__(self, params: LimiterParams | Schedule, variant: str = "cP", n_joints: int = 1) -> None:
        if not isinstance(params, (LimiterParams, Schedule)):
            raise ValueError(f"params must be a LimiterParams or a Schedule, got {type(params).__name__}")
        if int(n_joints) != n_joints or n_joints < 1:
            raise ValueError(f"n_joints must be a positive integer, got {n_joints!r}")
        self.params = params
        self.variant = _check_variant(variant)
        self.n_joints = int(n_joints)
        schedule = params if isinstance(params, Schedule) else None
        sets = schedule.sets if schedule is not None else (params,)
        coefs = []
        for p in sets:
            c = coefficients(p.arrays(self.n_joints))
            coefs.append([tuple(float(c[name][i]) for name in _COEFF_NAMES) for i in range(self.n_joints)])
        self.T = c["T"]
        self._iT, self._iT2, self._iT3 = c["iT"], c["iT2"], c["iT3"]
        self._coef = coefs[0]
        self._coefs = coefs
        self._schedule = schedule
        if schedule is not None:
            on, off = schedule.levels(self.n_joints)
            self._on = [on[:, i].tolist() for i in range(self.n_joints)]  # joint i's levels, Nm
            self._off = [off[:, i].tolist() for i in range(self.n_joints)]
            self._dwell = schedule.dwell
        self._build()
        self._shape = (self.n_joints,)
        self.reset(np.zeros(self.n_joints), np.zeros(self.n_joints))

    def _build(self) -> None:
        self._make = _step_factory(self.variant, self.n_joints)
        self._step = self._make(self.T, self._iT, self._iT2, self._iT3, self._coef)
        self._steps = {(0,) * self.n_joints: self._step}  # step per combination of active sets

    def _step_for(self, active: tuple[int, ...]) -> Callable:
        """The compiled step with joint i on set ``active[i]`` (built once per combination)."""
        step = self._steps.get(active)
        if step is None:
            if len(self._steps) >= MAX_COMPILED_STEPS:  # bounded memory however long a run chatters
                self._steps.pop(next(iter(self._steps)))
            coef = [self._coefs[s][i] for i, s in enumerate(active)]
            step = self._steps[active] = self._make(self.T, self._iT, self._iT2, self._iT3, coef)
        return step

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        for key in ("_step", "_steps", "_make", "_active_step"):  # compiled closures: rebuilt on unpickling
            state.pop(key, None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._build()
        if self._schedule is not None:
            self._set_active(self._active, self._ticks)

    def reset(self, q0: Any, pd0: Any) -> None:
        """Start at rest at position ``q0`` (rad) with desired position ``pd0`` (rad), both (n_joints,)."""
        q = _as_joint_vector(q0, self.n_joints, "q0")
        pd = _as_joint_vector(pd0, self.n_joints, "pd0")
        if not all(math.isfinite(x) for x in q + pd):
            raise ValueError(f"q0 and pd0 must be finite, got q0={q}, pd0={pd}")
        n = self.n_joints
        e = [qi - pi for qi, pi in zip(q, pd)]
        # flat: q_k, e_k, e_{k-1}, v_k, a_k, j_k (n each)
        self._state = (*q, *e, *e, *([0.0] * (3 * n)))
        if self._schedule is not None:  # the schedule's start: set 0, dwell elapsed
            self._set_active([0] * n, [self._dwell] * n)

    def step(self, f: Any, pd: Any) -> np.ndarray:
        """One step of eq. (28): force ``f`` (Nm) and desired position ``pd`` (rad) in, q_k (rad) out.

        A NaN or infinite input raises ``ValueError`` and leaves the state as it was.
        """
        shape = self._shape
        if type(f) is np.ndarray and f.dtype is _F64 and f.shape == shape:
            fl = f.tolist()
        else:
            fl = _as_joint_vector(f, self.n_joints, "f")
        if type(pd) is np.ndarray and pd.dtype is _F64 and pd.shape == shape:
            pl = pd.tolist()
        else:
            pl = _as_joint_vector(pd, self.n_joints, "pd")
        if self._schedule is None:
            state = self._step(fl, pl, self._state)
            if state is None:
                raise ValueError(f"non-finite input: f={fl}, pd={pl} (state unchanged)")
            self._state = state
            return np.array(state[: self.n_joints])
        # the schedule's rule (switch_floats) only when a joint may switch: past its dwell and |f| beyond the
        # active set's levels; otherwise the ticks count on (nothing to do once every joint's dwell is over)
        ticks = self._ticks
        dwell = self._dwell
        up, down = self._up, self._down
        switch = False
        for i, x in enumerate(fl):
            if ticks[i] >= dwell:
                x = -x if x < 0 else x
                if x > up[i] or x < down[i] or x != x:
                    switch = True
                    break
        if switch:
            active, ticks = switch_floats([abs(x) for x in fl], self._active, ticks, self._on, self._off, dwell)
        else:
            active = self._active
            if not self._settled:
                ticks = [t + 1 if t < dwell else dwell for t in ticks]
        step = self._step_for(tuple(active)) if switch else self._active_step
        state = step(fl, pl, self._state)
        if state is None:
            raise ValueError(f"non-finite input: f={fl}, pd={pl} (state unchanged)")
        self._state = state
        if switch or not self._settled:
            self._set_active(active, ticks)
        return np.array(state[: self.n_joints])

    def _set_active(self, active: list[int], ticks: list[int]) -> None:
        """Commit the schedule state and the levels that would move each joint off its active set."""
        self._active, self._ticks = active, ticks
        self._active_step = self._step_for(tuple(active))
        self._settled = all(t >= self._dwell for t in ticks)
        inf = math.inf
        self._up = [on[s] if s < len(on) else inf for on, s in zip(self._on, active)]
        self._down = [off[s - 1] if s > 0 else -inf for off, s in zip(self._off, active)]

    @property
    def active_set(self) -> np.ndarray:
        """Index of each joint's active parameter set at the last step (all 0 without a schedule)."""
        return np.array(self._active if self._schedule is not None else [0] * self.n_joints, dtype=np.int64)

    @property
    def schedule_state(self) -> tuple[np.ndarray, np.ndarray]:
        """(active set, steps since the last switch) per joint, as :meth:`Schedule.switch` takes and returns."""
        if self._schedule is None:
            return np.zeros(self.n_joints, dtype=np.int64), np.zeros(self.n_joints, dtype=np.int64)
        return np.array(self._active, dtype=np.int64), np.array(self._ticks, dtype=np.int64)

    @property
    def position(self) -> np.ndarray:
        """q_k, the last position command (rad)."""
        return np.array(self._state[: self.n_joints])

    @property
    def velocity(self) -> np.ndarray:
        """v_k = (q_k - q_{k-1}) / T (rad/s): the speedJ command."""
        n = self.n_joints
        return np.array(self._state[3 * n : 4 * n])

    @property
    def acceleration(self) -> np.ndarray:
        """a_k (rad/s^2)."""
        n = self.n_joints
        return np.array(self._state[4 * n : 5 * n])

    @property
    def jerk(self) -> np.ndarray:
        """j_k (rad/s^3)."""
        n = self.n_joints
        return np.array(self._state[5 * n :])


class BatchAdmittanceController:
    """Eq. (28) for ``batch_size`` independent robots at once; arrays of shape (batch_size, n_joints).

    ``params`` is one :class:`LimiterParams` for all robots or a sequence of one per robot (same T).
    Gives the same numbers, bit for bit, as :class:`AdmittanceController` on each robot.
    """

    def __init__(
        self,
        params: LimiterParams | Schedule | Sequence[LimiterParams | Schedule],
        variant: str = "cP",
        n_joints: int = 1,
        batch_size: int = 1,
    ) -> None:
        if int(batch_size) != batch_size or batch_size < 1:
            raise ValueError(f"batch_size must be a positive integer, got {batch_size!r}")
        if int(n_joints) != n_joints or n_joints < 1:
            raise ValueError(f"n_joints must be a positive integer, got {n_joints!r}")
        self.variant = _check_variant(variant)
        self.n_joints = int(n_joints)
        self.batch_size = int(batch_size)
        self.shape = (self.batch_size, self.n_joints)
        self._sched: dict[str, Any] | None = None
        self.set_params(params)
        z = np.zeros(self.shape)
        self.reset(z, z)

    def set_params(self, params: Params | Sequence[Params], index: Any = None) -> None:
        """Set the parameters (or schedules) of all robots, or of the robots ``index`` (an int, slice or index
        array). Setting a schedule does not reset the robots' schedule state (:meth:`reset` does)."""
        one = isinstance(params, (LimiterParams, Schedule))
        if index is None:
            self.params = [params] * self.batch_size if one else list(params)
            if len(self.params) != self.batch_size:
                raise ValueError(f"got {len(self.params)} parameter sets for a batch of {self.batch_size} robots")
        else:
            idx = np.atleast_1d(np.arange(self.batch_size)[index])
            plist = [params] * len(idx) if one else list(params)
            if len(plist) != len(idx):
                raise ValueError(f"got {len(plist)} parameter sets for {len(idx)} robots")
            if not any(isinstance(p, Schedule) for p in (*plist, *self.params)):
                new = coefficients(stack_params(plist, len(idx), self.n_joints))
                if new["T"] != self.T:
                    raise ValueError(f"all robots of a batch must share T={self.T}, got T={new['T']}")
                for name in _COEFF_NAMES:
                    self._c[name][idx] = new[name]
                for i, p in zip(idx, plist):
                    self.params[int(i)] = p
                return
            for p in plist:  # checked before anything changes
                if not isinstance(p, (LimiterParams, Schedule)):
                    raise ValueError(f"params must be LimiterParams or Schedules, got {type(p).__name__}")
                if p.T != self.T:
                    raise ValueError(f"all robots of a batch must share T={self.T}, got T={p.T}")
            for i, p in zip(idx, plist):
                self.params[int(i)] = p
        for i, p in enumerate(self.params):
            if not isinstance(p, (LimiterParams, Schedule)):
                raise ValueError(f"params[{i}] must be a LimiterParams or a Schedule, got {type(p).__name__}")
        if not any(isinstance(p, Schedule) for p in self.params):
            c = coefficients(stack_params(self.params, self.batch_size, self.n_joints))
            self._c = c
            self.T = c["T"]
            self._sched = None
            return
        self._set_schedules()

    def _set_schedules(self) -> None:
        """Coefficients per set (m = most sets of any robot; a plain set or a shorter schedule is padded with its
        last set behind levels of +inf, never reached), levels (m - 1, batch, n) and dwell (batch, 1)."""
        b, n = self.batch_size, self.n_joints
        scheds = [p if isinstance(p, Schedule) else Schedule.single(p) for p in self.params]
        m = max(len(s.sets) for s in scheds)
        on, off = np.full((m - 1, b, n), np.inf), np.full((m - 1, b, n), np.inf)
        for r, s in enumerate(scheds):
            lon, loff = s.levels(n)
            on[: len(lon), r], off[: len(loff), r] = lon, loff
        per_set = [
            coefficients(stack_params([s.sets[min(k, len(s.sets) - 1)] for s in scheds], b, n)) for k in range(m)
        ]
        self._c = per_set[0]
        self.T = self._c["T"]
        switched = ("hk", "jsk", "J", "nJ", "Jy", "nJy")
        big = np.full((1, b, n), np.inf)
        self._sched = {
            "on": on,
            "off": off,
            "dwell": np.array([[s.dwell] for s in scheds], dtype=np.int64),
            # the level that takes a joint in set k up (+inf in the last set) or down (-inf in set 0)
            "up": np.concatenate([on, big]),
            "down": np.concatenate([-big, off]),
            "coef": {name: np.stack([c[name] for c in per_set]) for name in switched},  # (m, batch, n)
        }
        if not hasattr(self, "_active"):
            self._active = np.zeros(self.shape, dtype=np.int64)
            self._ticks = np.broadcast_to(self._sched["dwell"], self.shape).copy()
        else:  # a robot given a schedule with fewer sets stays in its last one (never in a padded set)
            last = np.array([[len(s.sets) - 1] for s in scheds], dtype=np.int64)
            self._active = np.minimum(self._active, last)
        self._pick()

    def _pick(self) -> None:
        """The active sets' levels and coefficients, (batch, n) each, from ``_active`` (after a switch or set-up)."""
        sc, pick = self._sched, self._active[None]
        self._up = np.take_along_axis(sc["up"], pick, 0)[0]
        self._down = np.take_along_axis(sc["down"], pick, 0)[0]
        self._cur = {k: np.take_along_axis(v, pick, 0)[0] for k, v in sc["coef"].items()}

    def _as_batch(self, x: Any, name: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        if arr.shape != self.shape:
            try:
                arr = np.broadcast_to(arr, self.shape)
            except ValueError:
                raise ValueError(f"{name} must have shape {self.shape}, got shape {arr.shape}") from None
        return arr

    def reset(self, q0: Any, pd0: Any, index: Any = None) -> None:
        """Put all robots (or the robots ``index``) at rest at ``q0`` with desired position ``pd0`` (rad)."""
        q = self._as_batch(q0, "q0")
        pd = self._as_batch(pd0, "pd0")
        if not (np.isfinite(q).all() and np.isfinite(pd).all()):
            raise ValueError("q0 and pd0 must be finite")
        e = q - pd
        if self._sched is not None:  # the schedule's start: set 0, dwell elapsed
            start = np.broadcast_to(self._sched["dwell"], self.shape)
            if index is None:
                self._active, self._ticks = np.zeros(self.shape, dtype=np.int64), start.copy()
            else:
                self._active, self._ticks = self._active.copy(), self._ticks.copy()
                self._active[index], self._ticks[index] = 0, start[index]
            self._pick()
        if index is None:
            z = np.zeros(self.shape)
            self._state = (q.copy(), e.copy(), e.copy(), z, z.copy(), z.copy())
            return
        state = tuple(s.copy() for s in self._state)
        for s, val in zip(state, (q, e, e, 0.0, 0.0, 0.0)):
            s[index] = val if np.isscalar(val) else val[index]
        self._state = state

    def step(self, f: Any, pd: Any) -> np.ndarray:
        """One step of eq. (28) for every robot; ``f`` (Nm) and ``pd`` (rad) of shape (batch, n_joints).

        A NaN or infinite input anywhere raises ``ValueError`` naming the robots and leaves every state as it was.
        """
        f = self._as_batch(f, "f")
        pd = self._as_batch(pd, "pd")
        q1, e1, e2, v1, a1, _ = self._state
        c = self._c
        T = self.T
        js = (pd - q1) * c["iT3"]
        js += c["C1"] * e1
        js -= c["C2"] * e2
        js += c["C3"] * f
        js -= v1 * c["iT2"]
        js -= a1 * c["iT"]
        if not math.isfinite(js.sum()):
            bad = np.flatnonzero(~np.isfinite(js).all(axis=1))
            raise ValueError(f"non-finite f or pd for robots {bad.tolist()} (state unchanged)")
        sched = self._sched
        if sched is not None:
            # the rule of Schedule.switch: a quick test against the active sets' levels; the full rule and a new
            # pick of coefficients only on a step where some joint may switch
            af = np.abs(f)
            free = self._ticks >= sched["dwell"]
            if (free & ((af > self._up) | (af < self._down))).any():  # the input is finite: commit at once
                self._active, self._ticks = switch_arrays(
                    af, self._active, self._ticks, sched["on"], sched["off"], sched["dwell"]
                )
                self._pick()
            else:
                self._ticks = np.minimum(self._ticks + 1, sched["dwell"])
            c = {**c, **self._cur}
        if self.variant == "linear":
            j = js
        else:
            w = v1 * c["kv"]
            w += a1 * c["ka"]
            aa = a1 * c["iT"]
            if self.variant == "cP":
                jr = a1 * c["hk"]
                jb = np.minimum(np.maximum(-jr - c["jsk"], c["nJ"]), c["nJy"])
                jt = np.minimum(np.maximum(c["jsk"] - jr, c["Jy"]), c["J"])
            else:
                jb, jt = c["nJ"], c["J"]
            lo = np.maximum(np.maximum(c["nVd"] - w, c["nAd"] - aa), jb)
            hi = np.minimum(np.minimum(c["Vd"] - w, c["Ad"] - aa), jt)
            j = np.maximum(np.minimum(js, hi), lo)
        a = a1 + j * T
        v = v1 + a * T
        q = q1 + v * T
        self._state = (q, q - pd, e1, v, a, j)
        return q

    @property
    def active_set(self) -> np.ndarray:
        """Index of each robot's and joint's active parameter set at the last step, shape (batch, n_joints)."""
        return self._active.copy() if self._sched is not None else np.zeros(self.shape, dtype=np.int64)

    @property
    def position(self) -> np.ndarray:
        """q_k (rad), shape (batch, n_joints)."""
        return self._state[0]

    @property
    def velocity(self) -> np.ndarray:
        """v_k (rad/s), shape (batch, n_joints)."""
        return self._state[3]

    @property
    def acceleration(self) -> np.ndarray:
        """a_k (rad/s^2), shape (batch, n_joints)."""
        return self._state[4]

    @property
    def jerk(self) -> np.ndarray:
        """j_k (rad/s^3), shape (batch, n_joints)."""
        return self._state[5]
