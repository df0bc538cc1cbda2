"""Faults the emulator injects: ``KIND@SECONDS``, seconds after the control script starts running.

``protective_stop``, ``emergency_stop`` and ``safeguard_stop`` set the safety status bits and brake the arm
(ur_rtde's speedJ still returns True in a safeguard stop); ``reduced`` switches to reduced mode (the arm keeps
moving); ``speed_scaling`` scales every commanded velocity by ``fault.speed_scaling`` (default 0.5) and reports
it; ``pause`` pauses the program (runtime state 4, the arm brakes). ``drop`` closes every client connection
and leaves the program running with its last speedj until the watchdog fires; ``freeze`` stops the state
stream and the control script's handshake, keeps the connections open and keeps executing the last speedj
until the watchdog fires (``freeze@0``: frozen from the start, a peer that accepts and never answers);
``latency`` delays the state stream by ``fault.latency`` seconds (``--set fault.latency=0.02``, default 0.01).
"""

from __future__ import annotations

from dataclasses import dataclass

from admitgym.errors import ConfigError

KINDS = ("protective_stop", "emergency_stop", "safeguard_stop", "reduced", "speed_scaling", "pause", "drop", "freeze",
         "latency")  # fmt: skip


@dataclass(frozen=True)
class Fault:
    kind: str
    at_s: float


def parse_fault(text: str) -> Fault:
    """``KIND@SECONDS`` to a Fault; ConfigError naming the problem otherwise."""
    kind, sep, at = text.partition("@")
    if not sep:
        raise ConfigError(f"--fault {text!r}: expected KIND@SECONDS, e.g. protective_stop@1.5")
    if kind not in KINDS:
        raise ConfigError(f"--fault {text!r}: unknown kind {kind!r}; known: {', '.join(KINDS)}")
    try:
        at_s = float(at)
    except ValueError:
        raise ConfigError(f"--fault {text!r}: SECONDS must be a number") from None
    if not at_s >= 0:
        raise ConfigError(f"--fault {text!r}: SECONDS must be >= 0")
    return Fault(kind, at_s)
