"""Where the shipped configs live: the one place every layer asks for ``configs/``.

The YAML files a user may change (scenarios, the environment's context sets, training and sweep configs,
limiter profiles) are the checkout's ``configs/`` folder. The package carries them as ``admitgym/configs``:
in the source tree a symbolic link to ``../configs`` (so an editable install reads the files being edited),
in a built wheel a copy (``[tool.setuptools.package-data]``). Either way they are found through
:mod:`importlib.resources`, so the code never climbs out of the package with ``__file__``. The package must be
installed as files (not zipped); that is what pip does.

This module imports nothing of admitgym but the package itself: control, sim, envs, hardware, agents and cli
may all use it.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

#: The shipped configs: ``envs/``, ``profiles/``, ``scenarios/``, ``sweep/``, ``train/``.
CONFIG_DIR = Path(str(files("admitgym") / "configs"))


def config_dir(kind: str | None = None) -> Path:
    """The shipped configs' folder, or its subfolder ``kind`` (``"scenarios"``, ``"train"``, ...)."""
    return CONFIG_DIR / kind if kind else CONFIG_DIR


def resolve_config(path: str | Path, kind: str) -> Path:
    """The file a config argument names: a path that exists (relative to the working directory), else a bare
    name of a shipped one (``quick`` -> ``configs/train/quick.yaml`` for ``kind="train"``), else a path
    relative to the checkout (``configs/train/quick.yaml`` from any working directory). A name that matches
    nothing is returned as given, so the caller's reader reports the missing file."""
    p = Path(path)
    if p.exists():
        return p
    if not p.suffix and not p.parent.parts and (config_dir(kind) / f"{p}.yaml").is_file():
        return config_dir(kind) / f"{p}.yaml"
    if not p.is_absolute() and p.parts[:1] == ("configs",) and (CONFIG_DIR.joinpath(*p.parts[1:])).exists():
        return CONFIG_DIR.joinpath(*p.parts[1:])
    return p


def display_path(path: str | Path) -> str:
    """How a result file names a config: ``configs/...`` for a shipped one (so no path of this machine is
    recorded), else the path as given."""
    p = Path(path)
    try:
        return str(Path("configs") / p.resolve().relative_to(CONFIG_DIR.resolve()))
    except (ValueError, OSError):
        return str(path)
