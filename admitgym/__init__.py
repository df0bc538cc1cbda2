"""admitgym: admittance control with an acceleration-dependent jerk limiter for the UR3e.

Importing the package registers the Gymnasium environment ``admitgym/LimiterTuning-v0`` when Gymnasium is
installed; the controller (:mod:`admitgym.control`) and the hardware runner need numpy alone.
"""

from admitgym._version import __version__

__all__ = ["__version__"]

try:  # the runner deploys without Gymnasium; the environment is registered only where it can be made
    from admitgym.envs.registration import register_envs
except ImportError:  # pragma: no cover - Gymnasium or the envs package missing
    pass
else:
    register_envs()
