"""The twin's unknown parameters: their ranges and distributions (``configs/twin/ensemble.yaml``), draws from
them, and the scenario overrides a set of values stands for.

One parameter is a dotted scenario key with a range [lo, hi] and a distribution:

- ``uniform``: value = lo + u (hi - lo); ``log-uniform``: value = lo (hi / lo)^u (lo > 0), for u in [0, 1].
- ``multiple_of`` (a number or a dotted key such as ``physics.timestep``): the value is a multiple of that
  step. With ``uniform`` every multiple in [lo, hi] is equally likely (u picks one of the m multiples in equal
  bins); with ``log-uniform`` the continuous draw is rounded to the nearest multiple inside the range.
- ``joint: i`` on a per-joint key: the value replaces element i of the scenario's list of six.
- ``scale: true``: the value multiplies the scenario's value (every element of a per-joint key).

:func:`draw` takes N points of the unit cube, by Latin hypercube (``scipy.stats.qmc.LatinHypercube``: each
parameter's [0, 1] cut into N equal strata, one draw per stratum, strata paired at random) or by plain
independent uniform draws, from ``numpy.random.default_rng(seed)``, and maps them through the distributions.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from admitgym.configio import read_yaml
from admitgym.errors import ConfigError
from admitgym.paths import config_dir, display_path
from admitgym.sim.scenario import DEFAULTS_FLAT, Scenario

#: Where the twin's ensemble and calibration files live.
TWIN_CONFIG_DIR = config_dir("twin")
DEFAULT_ENSEMBLE = TWIN_CONFIG_DIR / "ensemble.yaml"
DISTRIBUTIONS = ("uniform", "log-uniform")
SAMPLING = ("latin-hypercube", "random")
#: Former names of scenario keys: fixing the former fixes the parameter of the current name.
ALIASES = {"servo.bandwidth_hz": "servo.pd_frequency_hz"}


def per_joint(key: str) -> bool:
    """A key that takes one value per joint (its default is a list of six)."""
    v = DEFAULTS_FLAT.get(key)
    return isinstance(v, list) and len(v) == 6


@dataclass(frozen=True)
class Parameter:
    """One unknown: a dotted scenario key, its range, distribution and source (see the module docstring)."""

    key: str
    lo: float
    hi: float
    distribution: str = "uniform"
    multiple_of: float | str | None = None
    joint: int | None = None
    scale: bool = False
    source: str = ""
    calibrate: bool = True  # False: the figures `admitgym calibrate` fits do not see it; held at the shipped value

    @property
    def label(self) -> str:
        """``key``, ``key[i]`` for one joint, ``key*`` for a scale factor."""
        return f"{self.key}[{self.joint}]" if self.joint is not None else f"{self.key}*" if self.scale else self.key

    def step(self, scenario: Scenario | None = None) -> float | None:
        """The grid the value lies on (``multiple_of`` resolved against the scenario or the defaults)."""
        if self.multiple_of is None or isinstance(self.multiple_of, float):
            return self.multiple_of
        return float(scenario.get(self.multiple_of) if scenario is not None else DEFAULTS_FLAT[self.multiple_of])

    def value(self, u: float, step: float | None = None) -> float:
        """The value at u in [0, 1] (the inverse of the distribution's CDF)."""
        u = min(max(float(u), 0.0), 1.0)
        lo, hi = self.lo, self.hi
        if step:
            m0, m1 = math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)
            if self.distribution == "uniform":
                m = m0 + min(int(u * (m1 - m0 + 1)), m1 - m0)
            else:
                m = min(max(round(lo * (hi / lo) ** u / step), m0), m1)
            return round(m * step, 12)
        if self.distribution == "log-uniform":
            return float(lo * (hi / lo) ** u)
        return float(lo + u * (hi - lo))

    def unit(self, value: float) -> float:
        """The u in [0, 1] of a value (the distribution's CDF), clipped to the range."""
        v = min(max(float(value), self.lo), self.hi)
        if self.hi == self.lo:
            return 0.5
        if self.distribution == "log-uniform":
            return math.log(v / self.lo) / math.log(self.hi / self.lo)
        return (v - self.lo) / (self.hi - self.lo)

    def describe(self) -> dict[str, Any]:
        """The parameter as it is written in the config (for result files)."""
        out: dict[str, Any] = {"key": self.key, "range": [self.lo, self.hi], "distribution": self.distribution}
        if self.joint is not None:
            out["joint"] = self.joint
        if self.scale:
            out["scale"] = True
        if self.multiple_of is not None:
            out["multiple_of"] = self.multiple_of
        if not self.calibrate:
            out["calibrate"] = False
        out["source"] = self.source
        return out


@dataclass(frozen=True)
class Unknowns:
    """The parameter space of a config file: its parameters and the sampling method."""

    parameters: tuple[Parameter, ...]
    sampling: str = "latin-hypercube"
    path: str = ""

    @property
    def labels(self) -> list[str]:
        return [p.label for p in self.parameters]

    def without(self, fixed_keys: Sequence[str]) -> Unknowns:
        """The parameters whose key (or its former name, :data:`ALIASES`) is not fixed (by a calibration file or
        ``--set``)."""
        fixed = set(fixed_keys) | {ALIASES[k] for k in fixed_keys if k in ALIASES}
        keep = tuple(p for p in self.parameters if p.key not in fixed)
        return Unknowns(keep, self.sampling, self.path)

    def fitted(self) -> Unknowns:
        """The parameters `admitgym calibrate` fits (those without ``calibrate: false``)."""
        return Unknowns(tuple(p for p in self.parameters if p.calibrate), self.sampling, self.path)

    def values(self, u: Sequence[float], scenario: Scenario | None = None) -> dict[str, float]:
        """{label: value} at a point u of the unit cube."""
        return {p.label: p.value(x, p.step(scenario)) for p, x in zip(self.parameters, u)}

    def overrides(self, values: Mapping[str, float], scenario: Scenario) -> dict[str, Any]:
        """The dotted scenario overrides that set ``values`` ({label: value}) on ``scenario``."""
        out: dict[str, Any] = {}
        for p in self.parameters:
            if p.label not in values:
                continue
            v = float(values[p.label])
            base = out.get(p.key, scenario.get(p.key))
            if per_joint(p.key):
                new = [float(x) for x in base]
                if p.joint is not None:
                    new[p.joint] = new[p.joint] * v if p.scale else v
                else:
                    new = [x * v for x in new] if p.scale else [v] * 6
                out[p.key] = new
            else:
                out[p.key] = float(base) * v if p.scale else v
        return out

    def draw(
        self, n: int, rng: np.random.Generator | int, scenario: Scenario | None = None
    ) -> tuple[np.ndarray, list[dict[str, float]]]:
        """(u of shape (n, d), [{label: value}] * n): n draws from ``rng`` (a Generator, or a seed for
        ``numpy.random.default_rng``), reproducible for a seed (see the module)."""
        rng = np.random.default_rng(rng)
        d = len(self.parameters)
        if self.sampling == "latin-hypercube" and d:
            from scipy.stats import qmc

            u = qmc.LatinHypercube(d, seed=rng).random(n) if n else np.zeros((0, d))
        else:
            u = rng.random((n, d))
        return u, [self.values(row, scenario) for row in u]

    def describe(self) -> dict[str, Any]:
        return {"path": self.path, "sampling": self.sampling, "parameters": [p.describe() for p in self.parameters]}


def _parameter(i: int, e: Any, where: str) -> Parameter:
    at = f"{where}: parameters[{i}]"
    if not isinstance(e, Mapping):
        raise ConfigError(f"{at}: expected a mapping with key, range, distribution, source")
    unknown = set(e) - {"key", "range", "distribution", "multiple_of", "joint", "scale", "source", "calibrate"}
    if unknown:
        raise ConfigError(f"{at}: unknown field(s) {sorted(unknown)}")
    key = e.get("key")
    if key not in DEFAULTS_FLAT:
        raise ConfigError(f"{at}: key {key!r} is not a scenario key")
    r = e.get("range")
    try:
        lo, hi = (float(x) for x in r)
    except (TypeError, ValueError):
        raise ConfigError(f"{at} ({key}): range must be [lo, hi], got {r!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
        raise ConfigError(f"{at} ({key}): range must be finite with lo <= hi, got {r!r}")
    dist = e.get("distribution", "uniform")
    if dist not in DISTRIBUTIONS:
        raise ConfigError(f"{at} ({key}): distribution must be one of {list(DISTRIBUTIONS)}, got {dist!r}")
    if dist == "log-uniform" and lo <= 0:
        raise ConfigError(f"{at} ({key}): a log-uniform range needs lo > 0, got {lo}")
    joint, scale = e.get("joint"), bool(e.get("scale", False))
    if joint is not None:
        if not per_joint(key):
            raise ConfigError(f"{at} ({key}): joint is only for per-joint keys")
        if isinstance(joint, bool) or not isinstance(joint, int) or not 0 <= joint < 6:
            raise ConfigError(f"{at} ({key}): joint must be 0..5, got {joint!r}")
    mult = e.get("multiple_of")
    if isinstance(mult, str):
        if mult not in DEFAULTS_FLAT:
            raise ConfigError(f"{at} ({key}): multiple_of {mult!r} is neither a number nor a scenario key")
    elif mult is not None:
        if isinstance(mult, bool) or not isinstance(mult, (int, float)) or not mult > 0:
            raise ConfigError(f"{at} ({key}): multiple_of must be > 0, got {mult!r}")
        mult = float(mult)
    if not isinstance(e.get("calibrate", True), bool):
        raise ConfigError(f"{at} ({key}): calibrate must be true or false")
    p = Parameter(key, lo, hi, dist, mult, joint, scale, str(e.get("source", "")), bool(e.get("calibrate", True)))
    step = p.step()
    if step and math.floor(hi / step + 1e-9) < math.ceil(lo / step - 1e-9):
        raise ConfigError(f"{at} ({key}): no multiple of {step} in the range {r!r}")
    return p


def load_unknowns(path: str | Path | None = None) -> Unknowns:
    """The parameter space of an ensemble config (default ``configs/twin/ensemble.yaml``)."""
    path = Path(path) if path is not None else DEFAULT_ENSEMBLE
    data = read_yaml(path, "twin ensemble config")
    if not isinstance(data, Mapping) or data.get("kind") != "twin-ensemble":
        raise ConfigError(f"{path}: kind: expected 'twin-ensemble'")
    if data.get("schema_version") != 1:
        raise ConfigError(f"{path}: schema_version: expected 1, got {data.get('schema_version')!r}")
    sampling = data.get("sampling", "latin-hypercube")
    if sampling not in SAMPLING:
        raise ConfigError(f"{path}: sampling must be one of {list(SAMPLING)}, got {sampling!r}")
    entries = data.get("parameters")
    if not isinstance(entries, list) or not entries:
        raise ConfigError(f"{path}: parameters: expected a non-empty list")
    params = tuple(_parameter(i, e, str(path)) for i, e in enumerate(entries))
    labels = [p.label for p in params]
    dup = {x for x in labels if labels.count(x) > 1}
    if dup:
        raise ConfigError(f"{path}: parameters listed twice: {sorted(dup)}")
    return Unknowns(params, sampling, display_path(path))
