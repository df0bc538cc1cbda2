"""Limiter profiles: the versioned, human-readable YAML file a user deploys on the robot.

A profile holds everything the runner needs and nothing it has to guess::

    schema_version: 1
    robot: ur3e
    variant: cP                 # cP | cN | linear
    T: 0.002                    # controller time step, s
    joints: [0]                 # robot joints the controller drives (0 = base)
    limiter:                    # one value per controlled joint (a scalar is broadcast)
      M: [0.0625]               # kg m^2
      B: [0.5]                  # Nm s/rad
      K: [1.0]                  # Nm/rad
      V: [1.5]                  # rad/s
      A: [5.0]                  # rad/s^2
      J: [300.0]                # rad/s^3
      P: [0.015]                # s
      H: [3000.0]               # 1/s
      Js: [500.0]               # rad/s^3
      Jy: [30.0]                # rad/s^3
    dead_zone: [6.0]            # F of eq. (38) per controlled joint, Nm
    torque_constants: [18, 18, 9.5, 4, 4, 4]   # k_t per robot joint, Nm/A
    speedj_acceleration: 5.0    # A*, speedJ's acceleration argument, rad/s^2
    safety:
      max_overruns: 10          # consecutive 2 ms cycle overruns before the runner stops
      joint_limits: [[-6.2832, 6.2832], ...]   # rad, per robot joint
    units: {...}                # optional; if present it must match admitgym.control.UNITS
    provenance: {...}           # code version, config and its hash, scenario set, seed, date
    evaluation: {...}           # figures measured when the profile was made

Version 2 carries a :class:`~admitgym.control.schedule.Schedule` (a scheduled limiter) in place of
``limiter``; everything else is as in version 1, and version 1 files load exactly as before::

    schema_version: 2
    ...
    schedule:
      dwell: 50                 # steps of T a joint stays in a set after a switch
      threshold_on: [[2.0]]     # Nm, one level per boundary between sets, each one value per controlled joint
      threshold_off: [[1.0]]    # Nm, below threshold_on (hysteresis)
      sets:                     # set 0 free motion, the last contact; they differ only in J, Js, Jy, H
        - name: free_motion
          limiter: {M: [0.0625], ...}     # as version 1's limiter
        - name: contact
          limiter: {M: [0.0625], ...}

Each set goes through every check of version 1's limiter (eq. (32), the documented ranges, the UR3e's speed,
acceleration and jerk limits), errors naming ``schedule.sets[i].limiter.SYMBOL``; the levels must lie within
the controlled joints' torque limits. A version 2 profile with one set (no levels) is allowed.

:func:`load` validates all of it and raises :class:`~admitgym.errors.ProfileError` naming the field;
:func:`save` writes atomically (a temporary file renamed over the target).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from admitgym import ur3e
from admitgym.configio import read_strict_yaml, write_atomic
from admitgym.control.admittance import VARIANTS
from admitgym.control.params import SYMBOLS, UNITS, LimiterParams
from admitgym.control.schedule import Schedule
from admitgym.errors import ProfileError

#: The newest schema this admitgym reads. A profile is written with the version its content needs: 1 for one
#: parameter set (``limiter``), 2 for a schedule; version 1 files load exactly as before.
SCHEMA_VERSION = 2
SCHEMA_VERSIONS = (1, 2)
#: schedule.dwell range, steps of T (10 s at 2 ms).
DWELL_RANGE = (0, 5000)
ROBOT_JOINTS = 6
#: The controller cycle every profile is made for: RTDE's 2 ms (500 Hz) on e-Series, s.
CYCLE_S = 0.002
#: Torque constants of the paper's UR3e, eq. (38), Nm/A.
PAPER_TORQUE_CONSTANTS = (18.0, 18.0, 9.5, 4.0, 4.0, 4.0)
#: Position limits of the UR3e, rad (UR3E.md).
UR3E_JOINT_LIMITS = ur3e.JOINT_LIMITS
#: Joint speed limits of the UR3e, rad/s (UR3E.md): pi for base, shoulder, elbow; 2 pi for the wrists.
UR3E_SPEED_LIMITS = ur3e.SPEED_LIMITS
#: Joint torque limits of the UR3e, Nm (UR3E.md, UR's "max joint torques"): the largest a motor can give.
UR3E_TORQUE_LIMITS = ur3e.TORQUE_LIMITS
#: Acceleration bound, rad/s^2, for the limiter's A and speedJ's A*. UR publishes no joint acceleration limit
#: for the UR3e (UR3E.md); 40 rad/s^2 is the largest acceleration ur_rtde's speedJ accepts (UR3E.md, ur_rtde).
ACCEL_MAX = 40.0
#: Documented ranges of the limiter's other symbols (inclusive): a virtual inertia, damping, stiffness (0
#: allowed: Experiment III of the paper runs K = 0) and the period P that are physically meaningful on a UR3e.
PARAM_RANGES = {
    "M": (1e-3, 100.0, "kg m^2"),
    "B": (0.0, 1e3, "Nm s/rad"),
    "K": (0.0, 1e4, "Nm/rad"),
    "P": (0.0, 1.0, "s"),
}
#: speedj_acceleration (A*) range, rad/s^2: below 0.5 the arm would take seconds to follow a zero command.
SPEEDJ_ACCEL_RANGE = (0.5, ACCEL_MAX)
#: Jerk bound for J and Jy, rad/s^3: ACCEL_MAX reached within one 2 ms cycle; a larger jerk limit is a step.
JERK_MAX = ACCEL_MAX / CYCLE_S
#: Bound for the intercept Js, rad/s^3 (only its projection onto [Jy, J] acts; the tuners keep Js/J <= 20).
JS_MAX = 20 * JERK_MAX
#: Plausible torque constants (after the gears), Nm/A: half to twice the paper's figure for each joint size.
TORQUE_CONSTANT_RANGES = tuple((0.5 * k, 2.0 * k) for k in PAPER_TORQUE_CONSTANTS)
#: safety.tracking_error: the largest |q_k - q| allowed, rad (range and default).
TRACKING_ERROR_RANGE, TRACKING_ERROR_DEFAULT = (0.0, 0.5), 0.1
#: safety.excursion: half-width of the box around the start q that the run may not leave, rad.
EXCURSION_RANGE, EXCURSION_DEFAULT = (0.0, math.pi), 0.5
#: safety.max_force_bias: the largest mean force estimate with the arm still at start, Nm.
FORCE_BIAS_RANGE, FORCE_BIAS_DEFAULT = (0.0, 20.0), 10.0
#: The largest profile file read, bytes.
MAX_FILE_BYTES = 64 * 1024
_SAFETY_KEYS = {"max_overruns", "joint_limits", "tracking_error", "excursion", "max_force_bias"}
_TOP_KEYS = {
    "schema_version", "robot", "variant", "T", "joints", "limiter", "dead_zone", "torque_constants",
    "speedj_acceleration", "safety", "units", "provenance", "evaluation", "description", "schedule",
}  # fmt: skip
_SCHEDULE_KEYS = {"dwell", "threshold_on", "threshold_off", "sets"}
_SET_KEYS = {"name", "limiter"}


@dataclass(frozen=True)
class Profile:
    """A validated limiter profile (see the module docstring for the file format and units).

    ``schedule`` (version 2) holds the parameter sets and their switching rule; ``params`` is then its set 0
    (given or not), the set whose V and A the runner's speed clip and braking margin use (shared by all sets).
    """

    params: LimiterParams | None = None
    joints: tuple[int, ...] = (0,)
    variant: str = "cP"
    dead_zone: tuple[float, ...] = (6.0,)
    torque_constants: tuple[float, ...] = PAPER_TORQUE_CONSTANTS
    speedj_acceleration: float = 5.0
    max_overruns: int = 10
    joint_limits: tuple[tuple[float, float], ...] = UR3E_JOINT_LIMITS
    tracking_error: float = TRACKING_ERROR_DEFAULT
    excursion: float = EXCURSION_DEFAULT
    max_force_bias: float = FORCE_BIAS_DEFAULT
    robot: str = "ur3e"
    provenance: dict[str, Any] = field(default_factory=dict)
    evaluation: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    schedule: Schedule | None = None
    set_names: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.schedule is not None:
            if not isinstance(self.schedule, Schedule):
                raise ProfileError(f"schedule: must be a Schedule, got {type(self.schedule).__name__}")
            n = len(tuple(self.joints))
            sched = _per_joint_schedule(self.schedule, n)
            object.__setattr__(self, "schedule", sched)
            if self.params is not None and _per_joint(self.params, n) != sched.sets[0]:
                raise ProfileError("params: must be the schedule's set 0 (or left out)")
            object.__setattr__(self, "params", sched.sets[0])
            names = tuple(str(x) for x in self.set_names) or tuple(f"set{i}" for i in range(len(sched.sets)))
            if len(names) != len(sched.sets) or len(set(names)) != len(names) or not all(names):
                raise ProfileError(f"schedule.sets: needs one distinct, non-empty name per set, got {list(names)}")
            object.__setattr__(self, "set_names", names)
        elif self.params is None:
            raise ProfileError("limiter: missing")
        elif self.set_names:
            raise ProfileError("set_names: only a profile with a schedule names its sets")
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "dead_zone", tuple(float(x) for x in self.dead_zone))
        object.__setattr__(self, "torque_constants", tuple(float(x) for x in self.torque_constants))
        object.__setattr__(self, "joint_limits", tuple((float(lo), float(hi)) for lo, hi in self.joint_limits))
        _check_profile(self)
        if any(not isinstance(getattr(self.params, s), tuple) for s in SYMBOLS):
            # store per-joint values for every symbol, so equal profiles compare equal
            arr = self.params.arrays(self.n_joints)
            object.__setattr__(self, "params", self.params.replace(**{s: tuple(arr[s]) for s in SYMBOLS}))

    @classmethod
    def from_run(
        cls,
        run_dir: str | os.PathLike[str],
        *,
        params: LimiterParams | None = None,
        schedule: Schedule | None = None,
        method: str | None = None,
        provenance: Mapping[str, Any] | None = None,
        **fields: Any,
    ) -> Profile:
        """A profile of a tuning run's result, its provenance read from ``run_dir/run.json`` (written by
        ``admitgym train`` and ``tune``): code version, method, the run, its config and the config's canonical
        hash, the scenario set, seed and date; ``provenance`` adds or replaces keys (e.g. context, calibration).
        ``fields`` are the profile's other fields (joints, dead_zone, description, set_names, ...)."""
        import datetime as dt
        import json

        from admitgym._version import code_version
        from admitgym.configio import config_hash

        run = Path(run_dir)
        try:
            meta = json.loads((run / "run.json").read_text())
        except FileNotFoundError:
            meta = {}
        except (OSError, json.JSONDecodeError) as exc:
            raise ProfileError(f"{run / 'run.json'}: unreadable ({exc})") from None
        config = meta.get("config", {}) if isinstance(meta.get("config"), dict) else {}
        env = config.get("env") or {}
        prov = {
            "code_version": code_version(),
            "method": method or meta.get("method"),
            "run": str(run),
            "config": config,
            "config_hash": meta.get("config_hash") or config_hash(config),
            "scenario_set": {
                "scenarios": env.get("scenarios") or ["contact", "hand"],
                "context_set": env.get("context_set", "train"),
            },
            "seed": meta.get("seed", config.get("seed")),
            "date": dt.datetime.now(dt.timezone.utc).isoformat(timespec="seconds"),
            **dict(provenance or {}),
        }
        return cls(params=params, schedule=schedule, provenance=prov, **fields)

    @property
    def n_joints(self) -> int:
        """Number of controlled joints."""
        return len(self.joints)

    @property
    def version(self) -> int:
        """The schema version the profile is written with: 2 with a schedule, else 1."""
        return 2 if self.schedule is not None else 1

    @property
    def limiter(self) -> LimiterParams | Schedule:
        """What the controller runs: the schedule, or the one parameter set."""
        return self.schedule if self.schedule is not None else self.params

    @property
    def sets(self) -> tuple[LimiterParams, ...]:
        """Every parameter set (one for version 1)."""
        return self.schedule.sets if self.schedule is not None else (self.params,)

    def set_field(self, i: int) -> str:
        """The file field of set ``i``'s parameters: ``limiter`` or ``schedule.sets[i].limiter``."""
        return "limiter" if self.schedule is None else f"schedule.sets[{i}].limiter"

    def to_dict(self) -> dict[str, Any]:
        """The file's content as plain YAML-able data."""
        data: dict[str, Any] = {
            "schema_version": self.version,
            "robot": self.robot,
        }
        if self.description:
            data["description"] = self.description
        data.update(
            {
                "variant": self.variant,
                "T": self.params.T,
                "joints": list(self.joints),
                **self._limiter_dict(),
                "dead_zone": [float(x) for x in self.dead_zone],
                "torque_constants": [float(x) for x in self.torque_constants],
                "speedj_acceleration": float(self.speedj_acceleration),
                "safety": {
                    "max_overruns": int(self.max_overruns),
                    "joint_limits": [[float(lo), float(hi)] for lo, hi in self.joint_limits],
                    "tracking_error": float(self.tracking_error),
                    "excursion": float(self.excursion),
                    "max_force_bias": float(self.max_force_bias),
                },
                "units": {**{s: UNITS[s] for s in (*SYMBOLS, "T")}, "dead_zone": "Nm",
                          "torque_constants": "Nm/A", "speedj_acceleration": "rad/s^2",
                          "joint_limits": "rad", "tracking_error": "rad", "excursion": "rad",
                          "max_force_bias": "Nm",
                          **({"threshold_on": "Nm", "threshold_off": "Nm", "dwell": "steps of T"}
                             if self.schedule is not None else {})},
                "provenance": dict(self.provenance),
                "evaluation": dict(self.evaluation),
            }
        )  # fmt: skip
        return data

    def _limiter_dict(self) -> dict[str, Any]:
        n = self.n_joints

        def lim(params: LimiterParams) -> dict[str, list[float]]:
            arr = params.arrays(n)
            return {s: [float(x) for x in arr[s]] for s in SYMBOLS}

        if self.schedule is None:
            return {"limiter": lim(self.params)}
        on, off = self.schedule.levels(n)
        return {
            "schedule": {
                "dwell": self.schedule.dwell,
                "threshold_on": on.tolist(),
                "threshold_off": off.tolist(),
                "sets": [{"name": name, "limiter": lim(p)} for name, p in zip(self.set_names, self.schedule.sets)],
            }
        }


def _per_joint(params: LimiterParams, n: int) -> LimiterParams:
    """``params`` with every symbol one value per joint (equal profiles compare equal)."""
    try:
        arr = params.arrays(n)
    except ValueError as exc:
        raise ProfileError(f"limiter: {exc}") from None
    return params.replace(**{s: tuple(float(x) for x in arr[s]) for s in SYMBOLS})


def _per_joint_schedule(s: Schedule, n: int) -> Schedule:
    try:
        on, off = s.levels(n)
    except ValueError as exc:
        raise ProfileError(f"schedule: {exc}") from None
    sets = []
    for i, p in enumerate(s.sets):
        try:
            sets.append(_per_joint(p, n))
        except ProfileError as exc:
            raise ProfileError(f"schedule.sets[{i}].{exc}") from None
    return Schedule(tuple(sets), tuple(tuple(x) for x in on.tolist()), tuple(tuple(x) for x in off.tolist()), s.dwell)


def _check_profile(p: Profile) -> None:
    if p.variant not in VARIANTS:
        raise ProfileError(f"variant: must be one of {list(VARIANTS)}, got {p.variant!r}")
    if not p.joints or len(set(p.joints)) != len(p.joints):
        raise ProfileError(f"joints: must be a non-empty list of distinct joint indices, got {list(p.joints)}")
    for j in p.joints:
        if isinstance(j, bool) or not isinstance(j, int) or not 0 <= j < ROBOT_JOINTS:
            raise ProfileError(f"joints: index {j!r} is not a UR3e joint (0..{ROBOT_JOINTS - 1})")
    n = len(p.joints)
    for i, params in enumerate(p.sets):
        pn = params.n_joints
        if pn is not None and pn != n:
            raise ProfileError(f"{p.set_field(i)}: parameters given for {pn} joints, but joints lists {n}")
    if p.params.T != CYCLE_S:
        raise ProfileError(f"T: must be the UR3e's RTDE cycle {CYCLE_S} s, got {p.params.T!r}")
    if len(p.dead_zone) != n:
        raise ProfileError(f"dead_zone: needs {n} values (one per controlled joint), got {len(p.dead_zone)}")
    for x in p.dead_zone:
        if not (math.isfinite(x) and x >= 0):
            raise ProfileError(f"dead_zone: values must be finite and >= 0 (Nm), got {list(p.dead_zone)}")
    if len(p.torque_constants) != ROBOT_JOINTS:
        raise ProfileError(
            f"torque_constants: needs {ROBOT_JOINTS} values (Nm/A, one per robot joint), got {len(p.torque_constants)}"
        )
    for j, (x, (lo, hi)) in enumerate(zip(p.torque_constants, TORQUE_CONSTANT_RANGES)):
        if not (math.isfinite(x) and lo <= x <= hi):
            raise ProfileError(
                f"torque_constants: joint {j} value {x!r} Nm/A is outside the plausible range [{lo:g}, {hi:g}]"
            )
    for i, params in enumerate(p.sets):
        arr = params.arrays(n)
        for sym, (lo, hi, unit) in PARAM_RANGES.items():
            for x in arr[sym]:
                if not (math.isfinite(float(x)) and lo <= float(x) <= hi):
                    raise ProfileError(f"{p.set_field(i)}.{sym}: {float(x)!r} {unit} is outside the documented "
                                       f"range [{lo:g}, {hi:g}] {unit}")  # fmt: skip
    if p.schedule is not None:
        d = p.schedule.dwell
        if not DWELL_RANGE[0] <= d <= DWELL_RANGE[1]:
            raise ProfileError(f"schedule.dwell: must be an integer in [{DWELL_RANGE[0]}, {DWELL_RANGE[1]}] steps, "
                               f"got {d!r}")  # fmt: skip
    a = p.speedj_acceleration
    lo, hi = SPEEDJ_ACCEL_RANGE
    if not (math.isfinite(a) and lo <= a <= hi):
        raise ProfileError(f"speedj_acceleration: must lie in [{lo:g}, {hi:g}] rad/s^2, got {a!r}")
    if isinstance(p.max_overruns, bool) or not (isinstance(p.max_overruns, int) and 1 <= p.max_overruns <= 500):
        raise ProfileError(f"safety.max_overruns: must be an integer in [1, 500], got {p.max_overruns!r}")
    if len(p.joint_limits) != ROBOT_JOINTS:
        raise ProfileError(f"safety.joint_limits: needs {ROBOT_JOINTS} [lo, hi] pairs, got {len(p.joint_limits)}")
    for i, (lo, hi) in enumerate(p.joint_limits):
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ProfileError(f"safety.joint_limits: joint {i} needs finite lo < hi (rad), got [{lo}, {hi}]")
        ulo, uhi = UR3E_JOINT_LIMITS[i]
        if lo < ulo or hi > uhi:
            raise ProfileError(
                f"safety.joint_limits: joint {i} [{lo}, {hi}] rad leaves the UR3e's range [{ulo:.4f}, {uhi:.4f}]"
            )
    for name, value, (lo, hi) in (
        ("tracking_error", p.tracking_error, TRACKING_ERROR_RANGE),
        ("excursion", p.excursion, EXCURSION_RANGE),
        ("max_force_bias", p.max_force_bias, FORCE_BIAS_RANGE),
    ):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (lo < value <= hi):
            raise ProfileError(f"safety.{name}: must lie in ({lo:g}, {hi:g}], got {value!r}")
    check_joints_limits(p, p.joints)


def check_joints_limits(p: Profile, joints: tuple[int, ...] | list[int]) -> None:
    """The UR3e's limits for ``p`` driving the robot ``joints`` (one per controlled joint, in order), for every
    parameter set: V within the joint speed limit, A within :data:`ACCEL_MAX`, J and Jy within :data:`JERK_MAX`,
    Js within :data:`JS_MAX`; the dead zone and a schedule's levels within the joint torque limit. ProfileError
    names the field (``limiter.J`` or ``schedule.sets[i].limiter.J``) and the value."""
    arrs = [params.arrays(len(joints)) for params in p.sets]
    for i, j in enumerate(joints):
        checks = []
        for k, arr in enumerate(arrs):
            f = p.set_field(k)
            checks += [
                (f"{f}.V", float(arr["V"][i]), UR3E_SPEED_LIMITS[j], "rad/s", "joint speed limit"),
                (f"{f}.A", float(arr["A"][i]), ACCEL_MAX, "rad/s^2", "acceleration bound"),
                (f"{f}.J", float(arr["J"][i]), JERK_MAX, "rad/s^3", "jerk bound"),
                (f"{f}.Jy", float(arr["Jy"][i]), JERK_MAX, "rad/s^3", "jerk bound"),
                (f"{f}.Js", float(arr["Js"][i]), JS_MAX, "rad/s^3", "intercept bound"),
            ]
        checks.append(("dead_zone", float(p.dead_zone[i]), UR3E_TORQUE_LIMITS[j], "Nm", "joint torque limit"))
        if p.schedule is not None:
            on, off = p.schedule.levels(len(joints))
            for name, levels in (("threshold_on", on), ("threshold_off", off)):
                checks += [(f"schedule.{name}[{lv}]", float(row[i]), UR3E_TORQUE_LIMITS[j], "Nm", "joint torque limit")
                           for lv, row in enumerate(levels)]  # fmt: skip
        for name, value, bound, unit, what in checks:
            if not value <= bound:
                raise ProfileError(
                    f"{name}: {value!r} {unit} for robot joint {j} exceeds the UR3e's {what} {bound:.6g} {unit}"
                )


def _finite(x: Any) -> bool:
    """A finite number that fits a float (a huge YAML integer overflows, never a traceback)."""
    try:
        return math.isfinite(float(x))
    except (OverflowError, ValueError, TypeError):
        return False


def _floats(value: Any, name: str) -> tuple[float, ...]:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if not _finite(value):
            raise ProfileError(f"{name}: must be a finite number, got {_short(value)}")
        return (float(value),)
    if not isinstance(value, list) or not value:
        raise ProfileError(f"{name}: must be a number or a non-empty list of numbers, got {value!r}")
    out = []
    for x in value:
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise ProfileError(f"{name}: every entry must be a number, got {x!r}")
        if not _finite(x):
            raise ProfileError(f"{name}: every entry must be finite, got {_short(x)}")
        out.append(float(x))
    return tuple(out)


def _number(value: Any, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not _finite(value):
        raise ProfileError(f"{name}: must be a finite number, got {_short(value)}")
    return float(value)


def _short(x: Any) -> str:
    r = repr(x)
    return r if len(r) <= 40 else r[:20] + f"... ({len(r)} characters)"


def from_dict(data: Any, source: str = "profile") -> Profile:
    """Validate file content (already parsed) and build a :class:`Profile`; errors name the field."""
    if not isinstance(data, Mapping):
        raise ProfileError(f"{source}: a profile is a YAML mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise ProfileError(f"{unknown[0]}: unknown field (known: {sorted(_TOP_KEYS)})")
    v2 = data.get("schema_version") == 2 and not isinstance(data.get("schema_version"), bool)
    body = "schedule" if v2 else "limiter"
    for key in ("schema_version", body, "joints", "T", "dead_zone", "torque_constants", "speedj_acceleration"):
        if key not in data:
            raise ProfileError(f"{key}: missing")
    version = data["schema_version"]
    if isinstance(version, bool) or not isinstance(version, int) or version not in SCHEMA_VERSIONS:
        raise ProfileError(f"schema_version: this admitgym reads versions {list(SCHEMA_VERSIONS)}, the file says "
                           f"{version!r}")  # fmt: skip
    if not v2 and "schedule" in data:
        raise ProfileError("schedule: a scheduled limiter needs schema_version 2")
    if v2 and "limiter" in data:
        raise ProfileError("limiter: a version 2 profile carries its parameter sets under schedule.sets")
    robot = data.get("robot", "ur3e")
    if robot != "ur3e":
        raise ProfileError(f"robot: only 'ur3e' is supported, got {robot!r}")
    joints = data["joints"]
    if not isinstance(joints, list) or not all(isinstance(j, int) and not isinstance(j, bool) for j in joints):
        raise ProfileError(f"joints: must be a list of joint indices, got {joints!r}")
    n = len(joints)
    if not v2:
        values = _limiter_values(data["limiter"], n, "limiter")
    units = data.get("units")
    if units is not None:
        if not isinstance(units, Mapping):
            raise ProfileError(f"units: must be a mapping, got {units!r}")
        for s, u in units.items():
            if s in UNITS and str(u) != UNITS[s]:
                raise ProfileError(f"units.{s}: admitgym uses {UNITS[s]!r}, the file says {u!r}")
    T = _number(data["T"], "T")
    schedule, set_names, params = None, (), None
    if not v2:
        try:
            params = LimiterParams(T=T, **values)
        except ValueError as exc:
            raise ProfileError(f"limiter: {exc}") from None
    else:
        schedule, set_names = _schedule(data["schedule"], n, T)
    safety = data.get("safety", {}) or {}
    if not isinstance(safety, Mapping):
        raise ProfileError(f"safety: must be a mapping, got {safety!r}")
    unknown_safety = sorted(set(safety) - _SAFETY_KEYS)
    if unknown_safety:
        raise ProfileError(f"safety.{unknown_safety[0]}: unknown field")
    limits = safety.get("joint_limits", [list(x) for x in UR3E_JOINT_LIMITS])
    if not isinstance(limits, list) or not all(isinstance(x, list) and len(x) == 2 for x in limits):
        raise ProfileError(f"safety.joint_limits: must be a list of [lo, hi] pairs, got {limits!r}")
    max_overruns = safety.get("max_overruns", 10)
    if isinstance(max_overruns, bool) or not isinstance(max_overruns, int) or not 1 <= max_overruns <= 500:
        raise ProfileError(f"safety.max_overruns: must be an integer in [1, 500] (overruns per second of 500 "
                           f"cycles), got {_short(max_overruns)}")  # fmt: skip
    dead_zone = _floats(data["dead_zone"], "dead_zone")
    if not isinstance(data["dead_zone"], list):
        raise ProfileError(f"dead_zone: must be a list of {n} value(s) (Nm, one per controlled joint)")
    if not isinstance(data["torque_constants"], list):
        raise ProfileError(f"torque_constants: must be a list of {ROBOT_JOINTS} values (Nm/A, one per robot joint)")
    extra = {
        key: _number(safety[key], f"safety.{key}")
        for key in ("tracking_error", "excursion", "max_force_bias")
        if key in safety
    }
    for key in ("provenance", "evaluation"):
        if not isinstance(data.get(key, {}) or {}, Mapping):
            raise ProfileError(f"{key}: must be a mapping")
    return Profile(
        params=params,
        schedule=schedule,
        set_names=set_names,
        joints=tuple(joints),
        variant=str(data.get("variant", "cP")),
        dead_zone=dead_zone,
        torque_constants=_floats(data["torque_constants"], "torque_constants"),
        speedj_acceleration=_number(data["speedj_acceleration"], "speedj_acceleration"),
        max_overruns=max_overruns,
        joint_limits=tuple((_number(lo, "safety.joint_limits"), _number(hi, "safety.joint_limits"))
                           for lo, hi in limits),
        robot=robot,
        **extra,
        provenance=dict(data.get("provenance", {}) or {}),
        evaluation=dict(data.get("evaluation", {}) or {}),
        description=str(data.get("description", "")),
    )  # fmt: skip


def _limiter_values(lim: Any, n: int, name: str) -> dict[str, tuple[float, ...]]:
    """The symbols of one ``limiter`` mapping, one value per joint; errors name ``name.SYMBOL``."""
    if not isinstance(lim, Mapping):
        raise ProfileError(f"{name}: must be a mapping of the symbols {list(SYMBOLS)}, got {lim!r}")
    bad = sorted(set(lim) - set(SYMBOLS))
    if bad:
        raise ProfileError(f"{name}.{bad[0]}: unknown symbol (known: {list(SYMBOLS)})")
    missing = [s for s in SYMBOLS if s not in lim]
    if missing:
        raise ProfileError(f"{name}.{missing[0]}: missing")
    values: dict[str, Any] = {}
    for s in SYMBOLS:
        vals = _floats(lim[s], f"{name}.{s}")
        if len(vals) not in (1, n):
            want = "1 value" if n == 1 else f"1 or {n} values"
            raise ProfileError(f"{name}.{s}: needs {want} (one per joint in joints), got {len(vals)}")
        values[s] = vals * n if len(vals) == 1 else vals
    return values


def _schedule(data: Any, n: int, T: float) -> tuple[Schedule, tuple[str, ...]]:
    """The ``schedule`` mapping of a version 2 file: its sets (each a ``limiter`` as in version 1, errors naming
    ``schedule.sets[i].limiter``), levels and dwell."""
    if not isinstance(data, Mapping):
        raise ProfileError(f"schedule: must be a mapping of {sorted(_SCHEDULE_KEYS)}, got {_short(data)}")
    unknown = sorted(set(data) - _SCHEDULE_KEYS)
    if unknown:
        raise ProfileError(f"schedule.{unknown[0]}: unknown field (known: {sorted(_SCHEDULE_KEYS)})")
    sets_data = data.get("sets")
    if not isinstance(sets_data, list) or not sets_data:
        raise ProfileError(f"schedule.sets: must be a non-empty list of parameter sets, got {_short(sets_data)}")
    sets, names = [], []
    for i, item in enumerate(sets_data):
        where = f"schedule.sets[{i}]"
        if not isinstance(item, Mapping) or "limiter" not in item:
            raise ProfileError(f"{where}: must be a mapping with a limiter (and a name), got {_short(item)}")
        bad = sorted(set(item) - _SET_KEYS)
        if bad:
            raise ProfileError(f"{where}.{bad[0]}: unknown field (known: {sorted(_SET_KEYS)})")
        name = item.get("name", f"set{i}")
        if not isinstance(name, str) or not name:
            raise ProfileError(f"{where}.name: must be a non-empty string, got {_short(name)}")
        values = _limiter_values(item["limiter"], n, f"{where}.limiter")
        try:
            sets.append(LimiterParams(T=T, **values))
        except ValueError as exc:
            raise ProfileError(f"{where}.limiter: {exc}") from None
        names.append(name)
    nb = len(sets) - 1
    levels = {}
    for key in ("threshold_on", "threshold_off"):
        raw = data.get(key, [])
        if not isinstance(raw, list) or len(raw) != nb:
            raise ProfileError(f"schedule.{key}: needs {nb} level(s) (Nm, one per boundary between {nb + 1} sets), "
                               f"got {_short(raw)}")  # fmt: skip
        out = []
        for lv, x in enumerate(raw):
            vals = _floats(x, f"schedule.{key}[{lv}]")
            if len(vals) not in (1, n):
                raise ProfileError(f"schedule.{key}[{lv}]: needs 1 or {n} values (Nm, one per controlled joint), "
                                   f"got {len(vals)}")  # fmt: skip
            out.append(vals * n if len(vals) == 1 else vals)
        levels[key] = tuple(out)
    dwell = data.get("dwell", 0)
    if isinstance(dwell, bool) or not isinstance(dwell, int) or not DWELL_RANGE[0] <= dwell <= DWELL_RANGE[1]:
        raise ProfileError(f"schedule.dwell: must be an integer in [{DWELL_RANGE[0]}, {DWELL_RANGE[1]}] steps of T, "
                           f"got {_short(dwell)}")  # fmt: skip
    try:
        schedule = Schedule(tuple(sets), levels["threshold_on"], levels["threshold_off"], dwell)
    except ValueError as exc:
        raise ProfileError(f"schedule: {exc}") from None
    if len(set(names)) != len(names):
        raise ProfileError(f"schedule.sets: the names must differ, got {names}")
    return schedule, tuple(names)


def load(path: str | os.PathLike[str]) -> Profile:
    """Read and validate a profile file; a bad file raises ``ProfileError`` naming the field and the problem."""
    path = Path(path)
    data = read_strict_yaml(path, "profile file", error=ProfileError, max_bytes=MAX_FILE_BYTES)
    try:
        return from_dict(data, source=str(path))
    except ProfileError as exc:
        raise ProfileError(f"{path}: {exc}") from None
    except OverflowError:  # a number too large for a float anywhere not checked field by field
        raise ProfileError(f"{path}: a number is too large for a float") from None


def dumps(profile: Profile) -> str:
    """The profile as YAML text, with a header comment."""
    header = (
        "# admitgym limiter profile: eq. (28) parameters per controlled joint, for `admitgym run`.\n"
        "# Units are listed under `units`. Validate with `admitgym evaluate --profile THIS_FILE`.\n"
    )
    body = yaml.dump(profile.to_dict(), Dumper=_NoAliasDumper, sort_keys=False, default_flow_style=None, width=100)
    return header + body


class _NoAliasDumper(yaml.SafeDumper):
    """SafeDumper that writes a repeated object out again: the loader refuses anchors and aliases."""

    def ignore_aliases(self, data: Any) -> bool:
        return True


def save(profile: Profile, path: str | os.PathLike[str]) -> Path:
    """Write ``profile`` to ``path`` atomically: an interrupted write leaves any earlier file intact."""
    return write_atomic(path, dumps(profile))


def paper_profile(joints: tuple[int, ...] = (0,), dead_zone: tuple[float, ...] | None = None) -> Profile:
    """Table 1 of the paper for the given joints (dead zone F = 6 Nm per joint by default, Experiment II)."""
    n = len(joints)
    return Profile(
        params=LimiterParams.paper(),
        joints=tuple(joints),
        dead_zone=tuple(dead_zone) if dead_zone is not None else (6.0,) * n,
        description="The paper's Table 1 (hand-tuned), T = 2 ms, A* = 5 rad/s^2, F = 6 Nm (Experiment II).",
        provenance={"source": "paper Table 1 and section 4.3 (Experiment II)"},
    )
