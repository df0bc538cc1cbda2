"""admitgym: admittance control with an acceleration-dependent jerk limiter for the UR3e.

Importing the package loads nothing but its version: the controller (:mod:`admitgym.control`) and the
hardware runner need numpy alone. The Gymnasium environment ``admitgym/LimiterTuning-v0`` is registered by
``import admitgym.envs`` (Gymnasium 1.x loads no plugin entry points), or in one line with
``gymnasium.make("admitgym.envs:admitgym/LimiterTuning-v0")``.
"""

from admitgym._version import __version__

__all__ = ["__version__"]
