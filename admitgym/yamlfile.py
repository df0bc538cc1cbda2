"""The former name of :mod:`admitgym.configio` (kept for imports written before it)."""

from admitgym.configio import read_strict_yaml, read_yaml, write_atomic

__all__ = ["read_strict_yaml", "read_yaml", "write_atomic"]
