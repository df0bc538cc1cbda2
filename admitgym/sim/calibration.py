"""Twin calibration files: ``admitgym identify``'s (the measured speedJ servo of a real arm) and
``admitgym calibrate``'s (the twin fitted to the paper's robot).

The file's ``servo`` block holds ``dead_time`` (s), ``bandwidth_hz`` (Hz) and ``accel_limit`` (A*, rad/s^2);
an optional ``overrides`` block (``admitgym calibrate``) maps any dotted scenario key to its value.
:func:`calibration_overrides` turns both into scenario overrides (dotted keys; ``overrides`` wins over
``servo``), rounding the dead time to the nearest multiple of the physics step, which the twin's delay line
needs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from admitgym.configio import read_yaml
from admitgym.errors import ConfigError

SERVO_KEYS = ("dead_time", "bandwidth_hz", "accel_limit")


def calibration_overrides(path: str | Path | None, physics_step: float = 0.0005) -> dict[str, Any]:
    """``{"servo.dead_time": ..., "servo.bandwidth_hz": ..., "servo.accel_limit": ...}`` from a calibration file.

    ``None`` gives ``{}``. A missing, malformed or out-of-range file is a ``ConfigError`` naming the field.
    """
    if path is None:
        return {}
    path = Path(path)
    data = read_yaml(path, "twin calibration file")
    if not isinstance(data, dict) or data.get("kind") != "twin-calibration":
        raise ConfigError(
            f"--calibration {path}: kind: expected 'twin-calibration' "
            "(a file of `admitgym identify` or `admitgym calibrate`)"
        )
    if data.get("schema_version") != 1:
        raise ConfigError(f"--calibration {path}: schema_version: expected 1, got {data.get('schema_version')!r}")
    servo = data.get("servo")
    if not isinstance(servo, dict):
        raise ConfigError(f"--calibration {path}: servo: missing")
    out: dict[str, Any] = {}
    for key in SERVO_KEYS:
        if key not in servo:
            continue
        v = servo[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not v >= 0:
            raise ConfigError(f"--calibration {path}: servo.{key}: must be a number >= 0, got {v!r}")
        out[f"servo.{key}"] = float(v)
    extra = data.get("overrides", {})
    if not isinstance(extra, dict):
        raise ConfigError(f"--calibration {path}: overrides: expected a mapping of dotted scenario keys")
    if extra:
        from admitgym.sim.scenario import make_scenario

        try:
            sc = make_scenario().with_overrides(extra)
        except ConfigError as exc:
            raise ConfigError(f"--calibration {path}: overrides: {exc}") from None
        out.update({k: sc.get(k) for k in extra})  # as validated: numbers, lists of six
    if "servo.dead_time" in out:
        out["servo.dead_time"] = round(round(out["servo.dead_time"] / physics_step) * physics_step, 9)
    return out
