"""``admitgym emulate``: a UR controller on a loopback address for the real ur_rtde client."""

from __future__ import annotations

import argparse

COMMAND = "emulate"
HELP = "run a loopback UR controller emulator (RTDE, dashboard, script port) for ur_rtde"
DESCRIPTION = """\
Emulate a UR e-Series controller on a loopback address: RTDE on 30004, the dashboard on 29999 and the
control-script port 30003, enough for ur_rtde's RTDEControlInterface and RTDEReceiveInterface with their
default flags (speedJ, speedStop, stopScript, setWatchdog and the getters).

Physics 'kinematic' integrates the ramped speedJ velocity after a dead time (keys: servo.dead_time,
servo.bandwidth_hz, robot.q0, robot.torque_constants, current.noise, seed); 'twin' drives the MuJoCo twin
(with --scenario contact, the pole of Experiment II; a hand, --scenario hand or --set world.hand.path=..., runs
its script from the client's first program). Faults KIND@SECONDS (seconds after the control script
starts): protective_stop, emergency_stop, safeguard_stop, reduced, speed_scaling (fault.speed_scaling,
default 0.5), pause, drop (the program runs on until the watchdog), freeze (the stream stops, the last
speedj runs on until the watchdog; freeze@0: accepts and never answers), latency (fault.latency seconds,
default 0.01). Prints READY once listening; stops after --duration seconds.
"""


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", default="127.0.0.1", help="loopback address to listen on (127.x.y.z)")
    parser.add_argument("--physics", choices=("twin", "kinematic"), default="twin")
    parser.add_argument("--scenario", choices=("contact", "hand", "none"), default="none")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="settings",
                        help="override a physics setting (YAML value), repeatable")  # fmt: skip
    parser.add_argument("--fault", action="append", default=[], metavar="KIND@SECONDS", help="inject a fault")
    parser.add_argument("--duration", type=float, default=60.0, help="stop after this many seconds (default 60)")
    parser.add_argument("--events", metavar="PATH", help="write the event log (JSON lines) here")


def parse_settings(items: list[str]) -> dict:
    """``KEY=VALUE`` strings to a dict, values read as YAML (numbers, lists, strings)."""
    from admitgym.configio import parse_assignments

    return parse_assignments(items, "--set")


def run(args: argparse.Namespace) -> int:
    import signal
    import sys

    from admitgym.errors import ConfigError
    from admitgym.hardware.emulator import Emulator, check_loopback, make_physics, parse_fault

    host = check_loopback(args.host)
    if not 0 < args.duration <= 24 * 3600:
        raise ConfigError("--duration must be in (0, 86400] seconds")
    faults = [parse_fault(f) for f in args.fault]
    settings = parse_settings(args.settings)
    latency = float(settings.pop("fault.latency", 0.01))
    scaling = float(settings.pop("fault.speed_scaling", 0.5))
    if not 0 < scaling <= 1:
        raise ConfigError(f"--set fault.speed_scaling={scaling}: must lie in (0, 1]")
    physics = make_physics(args.physics, args.scenario, settings)
    emu = Emulator(host, physics, faults, duration_s=args.duration, event_log=args.events, latency_s=latency,
                   speed_scaling=scaling)  # fmt: skip
    emu.start()

    def _stop(signum, frame):
        emu.stop()

    signal.signal(signal.SIGTERM, _stop)
    signal.signal(signal.SIGINT, _stop)
    print(f"READY {host} rtde=30004 dashboard=29999 script=30003 physics={args.physics}", flush=True)
    emu.run()
    s = emu.summary()
    print(f"emulator: speedJ {s['speedj_count']} at {s['speedj_rate_hz']:.1f} Hz, max |qd| "
          f"{s['speedj_max_abs_qd']:.4f} rad/s", file=sys.stderr)  # fmt: skip
    return 0
