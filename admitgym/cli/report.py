"""``admitgym report``: the tuning map of a sweep, as Markdown with PNG plots."""

from __future__ import annotations

import argparse

COMMAND = "report"
HELP = "write the tuning map (Markdown + PNG) of a sweep: fronts, parameter effects, tuning rules"
DESCRIPTION = """\
Read a sweep directory of `admitgym sweep` (results.csv and every trial's history.csv) and write a report a
person can read: the vibration-responsiveness front per context (dead time x contact stiffness class) with
Table 1 and cN marked, how vibration, responsiveness error and contact loss depend on each of J, Js, Jy, H,
the dead time and the contact stiffness, the tuned profiles on the held-out front with their parameters, and
tuning rules computed from the data (for example the J/A below which contact is lost), or a plain statement
that the data do not support one. cN is simulated once per context (--no-cn skips it).

Examples:
  admitgym report --sweep runs/tiny
  admitgym report --sweep runs/map --out docs/tuning-map
"""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--sweep", required=True, metavar="DIR", help="a sweep directory of `admitgym sweep`")
    p.add_argument("--out", metavar="DIR", help="where to write report.md and the PNGs (default DIR/report)")
    p.add_argument("--no-cn", action="store_true", help="do not simulate cN per context for the front plots")


def run(args: argparse.Namespace) -> int:
    from admitgym.studies.report import write_report

    path = write_report(args.sweep, args.out, cn=not args.no_cn)
    print(f"report: {path}")
    return 0
