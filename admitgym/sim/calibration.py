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


def file_sha256(path: str | Path) -> str:
    """The sha256 (hex) of a file's bytes; a missing file is a ``ConfigError`` naming it."""
    import hashlib

    try:
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except FileNotFoundError:
        raise ConfigError(f"calibration file {path}: missing") from None
    except OSError as exc:
        raise ConfigError(f"calibration file {path}: cannot be read ({exc.strerror})") from None


def calibration_record(path: str | Path) -> dict[str, Any]:
    """What a run or a profile records of the calibration it was tuned on: ``{"path": absolute path,
    "sha256": of the file's bytes, "servo": {dead_time, bandwidth_hz, accel_limit, ...}}`` (the servo overrides
    :func:`calibration_overrides` applies, without the ``servo.`` prefix) plus ``"overrides"`` (dotted keys)
    when the file also fixes keys outside ``servo``."""
    cal = calibration_overrides(path)
    record: dict[str, Any] = {
        "path": str(Path(path).resolve()),
        "sha256": file_sha256(path),
        "servo": {k.split(".", 1)[1]: v for k, v in cal.items() if k.startswith("servo.")},
    }
    other = {k: v for k, v in cal.items() if not k.startswith("servo.")}
    if other:
        record["overrides"] = other
    return record


def check_calibration(record: Any, where: str, hint: str = "") -> Path:
    """The path of a recorded calibration (:func:`calibration_record`) once its file is found unchanged.

    A record without a path, a missing file or one whose sha256 differs from the recorded one is a
    ``ConfigError`` naming ``where`` (e.g. the profile) and the path, followed by ``hint``.
    """
    if not isinstance(record, dict) or not isinstance(record.get("path"), str) or not record["path"]:
        raise ConfigError(f"{where}: calibration: expected {{path, sha256, servo}}, got {record!r}")
    path = Path(record["path"])
    tail = f"; {hint}" if hint else ""
    if not path.is_file():
        raise ConfigError(f"{where}: its calibration file {path} is missing{tail}")
    now = file_sha256(path)
    if record.get("sha256") and now != record["sha256"]:
        raise ConfigError(
            f"{where}: its calibration file {path} has changed (sha256 {now[:12]}..., recorded "
            f"{str(record['sha256'])[:12]}...){tail}"
        )
    return path
