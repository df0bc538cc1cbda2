"""``admitgym run``: deploy a limiter profile on a UR3e through ur_rtde at 500 Hz."""

from __future__ import annotations

import argparse

COMMAND = "run"
HELP = "run a limiter profile on a UR3e (or the emulator) through ur_rtde at 500 Hz"
DESCRIPTION = """\
Run the admittance controller of eq. (28) with a limiter profile on a UR3e through ur_rtde: every 2 ms read
the joint angles and currents, estimate the external torque (eq. 38: torque constants, dead zone, a gravity
model of the UR3e), step the controller and send speedJ (clipped to the profile's V) for the controlled joints,
zero for the others. The robot's watchdog stops the arm if this computer stops sending.

Fail-safe: the profile is validated before anything connects; the RTDE port must answer a protocol request
within --connect-timeout; a non-finite reading, a protective or emergency stop, a lost or stalled connection,
repeated cycle overruns, a joint limit, SIGINT or SIGTERM each end the run with speedStop, stopScript,
disconnect and the log flushed, a one-line message and a non-zero exit status (see docs/hardware.md).
Needs numpy, PyYAML and ur_rtde only.
"""


def configure(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--profile", required=True, metavar="PATH", help="limiter profile (YAML)")
    parser.add_argument("--robot", required=True, metavar="HOST", help="robot (or emulator) address")
    parser.add_argument("--joints", metavar="0,1,...", help="robot joints to control (default: the profile's)")
    parser.add_argument("--duration", type=float, metavar="S", help="stop after S seconds (default: until SIGINT)")
    ref = parser.add_mutually_exclusive_group()
    ref.add_argument("--hold", action="store_true", help="hold the start position as p_d (the default)")
    ref.add_argument("--pd", metavar="FILE", help="p_d from a CSV: time, one column (rad) per controlled joint")
    parser.add_argument("--log", metavar="PATH", help="CSV log, one row per cycle, flushed as it goes")
    parser.add_argument("--max-overruns", type=int, metavar="N", help="overruns allowed within 1 s (default: profile)")
    parser.add_argument("--watchdog-hz", type=float, default=20.0, help="ur_rtde watchdog minimum frequency")
    parser.add_argument("--stall-timeout", type=float, default=0.1, metavar="S",
                        help="no new robot state for S seconds is a lost connection (default 0.1)")  # fmt: skip
    parser.add_argument("--connect-timeout", type=float, default=2.0, metavar="S", help="RTDE probe deadline")


def run(args: argparse.Namespace) -> int:
    import os
    import sys

    from admitgym import profile as profiles
    from admitgym.errors import ConfigError
    from admitgym.hardware.log import CycleLog
    from admitgym.hardware.robot import URRobot
    from admitgym.hardware.runner import FileReference, HoldReference, Runner, check_joints

    prof = profiles.load(args.profile)  # validated before anything connects
    joints = None
    if args.joints:
        try:
            joints = [int(x) for x in args.joints.split(",")]
        except ValueError:
            raise ConfigError(f"--joints {args.joints!r}: comma-separated joint numbers expected") from None
    joints = check_joints(prof, joints)
    if args.duration is not None and not args.duration > 0:
        raise ConfigError("--duration must be positive")
    if args.max_overruns is not None and args.max_overruns < 0:
        raise ConfigError("--max-overruns must be >= 0")
    if not 0.004 <= args.stall_timeout <= 2.0:
        raise ConfigError("--stall-timeout must lie in [0.004, 2] s (ur_rtde itself gives up after 2.5 s)")
    if not 0 < args.connect_timeout <= 60:
        raise ConfigError("--connect-timeout must lie in (0, 60] s")
    reference = FileReference(args.pd, len(joints)) if args.pd else HoldReference()
    log = CycleLog(args.log, joints)
    try:
        robot = URRobot(args.robot, deadline_s=args.connect_timeout + 5.0, probe_timeout_s=args.connect_timeout)
    except BaseException:
        log.close()
        raise

    def on_fault(reason: str, message: str) -> None:
        print(f"admitgym run: {reason.replace('_', ' ')}: {message}; stopping the arm", file=sys.stderr, flush=True)

    runner = Runner(prof, robot, reference, duration_s=args.duration, log=log, max_overruns=args.max_overruns,
                    watchdog_hz=args.watchdog_hz, joints=joints, on_fault=on_fault,
                    stall_s=args.stall_timeout)  # fmt: skip
    result = runner.run()
    print(result.summary(joints), flush=True)
    if robot.abandoned:
        # ur_rtde's destructors would block on the dead stream: leave without them (the log is closed)
        sys.stderr.flush()
        os._exit(result.exit_status)
    return result.exit_status
