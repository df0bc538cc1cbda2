"""The ``admitgym`` command line: one module per verb in this package.

Each verb module defines ``COMMAND`` (its name), ``HELP`` (one line), ``DESCRIPTION`` (the ``--help`` text),
``configure(parser)`` and ``run(args) -> int``. Modules import their heavy dependencies inside ``run`` so that
``admitgym run`` (the hardware runner) never loads MuJoCo or torch.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence

from admitgym._version import __version__
from admitgym.errors import AdmitgymError

_ORDER = (
    "quickstart", "describe", "reproduce", "train", "tune", "compare", "evaluate", "export",
    "run", "emulate", "identify", "calibrate", "sweep", "report",
)  # fmt: skip


def _verb_modules() -> list:
    names = [m.name for m in pkgutil.iter_modules(__path__) if not m.name.startswith("_")]
    names.sort(key=lambda n: (_ORDER.index(n) if n in _ORDER else len(_ORDER), n))
    return [importlib.import_module(f"{__name__}.{n}") for n in names]


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with every verb."""
    parser = argparse.ArgumentParser(
        prog="admitgym",
        description=(
            "Admittance control with an acceleration-dependent jerk limiter (eq. 28) for the UR3e: "
            "analyse it, reproduce the paper's experiments in a MuJoCo twin, tune its parameters, "
            "and deploy a profile on the robot."
        ),
        epilog="Run 'admitgym VERB --help' for the options of each verb.",
    )
    parser.add_argument("--version", action="version", version=f"admitgym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="VERB", required=True)
    for mod in _verb_modules():
        p = sub.add_parser(
            mod.COMMAND,
            help=mod.HELP,
            description=getattr(mod, "DESCRIPTION", mod.HELP),
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        mod.configure(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point: parse, run the verb, turn expected errors into one line on stderr and exit status 2.

    Expected errors are :class:`AdmitgymError` (bad input, config or profile; verbs raise ``ConfigError`` for
    bad flags) and a file that cannot be opened. Anything else, a bare ``ValueError`` included, is a bug and
    leaves with its traceback.
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except KeyboardInterrupt:
        print("admitgym: interrupted", file=sys.stderr)
        return 130
    except (AdmitgymError, FileNotFoundError, PermissionError, IsADirectoryError) as exc:
        print(f"admitgym {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
