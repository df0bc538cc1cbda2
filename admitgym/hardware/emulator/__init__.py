"""A loopback UR controller emulator for the real ur_rtde client (``admitgym emulate``)."""

from admitgym.hardware.emulator.events import EventLog, read_events
from admitgym.hardware.emulator.faults import KINDS, Fault, parse_fault
from admitgym.hardware.emulator.physics import KinematicPhysics, make_physics
from admitgym.hardware.emulator.server import Emulator, check_loopback

__all__ = ["KINDS", "Emulator", "EventLog", "Fault", "KinematicPhysics", "check_loopback", "make_physics",
           "parse_fault", "read_events"]  # fmt: skip
