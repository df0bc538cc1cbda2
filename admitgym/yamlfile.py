"""Reading the project's YAML files with errors a user can act on."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from admitgym.errors import ConfigError


def read_yaml(path: str | Path, what: str, error: type[Exception] = ConfigError) -> Any:
    """The parsed content of ``path``; a missing, unreadable or malformed file raises ``error`` naming the path
    and ``what`` the file should be (e.g. "training config")."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise error(f"{path}: no such {what}") from None
    except OSError as exc:
        raise error(f"{path}: cannot read the {what} ({exc.strerror})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise error(f"{path}: the {what} is not valid YAML ({str(exc).splitlines()[0]})") from None
