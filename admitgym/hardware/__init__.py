"""Deployment on a UR3e through ur_rtde: the 500 Hz runner, eq. (38), gravity, identification, an emulator.

Imports numpy, a YAML reader and ur_rtde only (never MuJoCo, torch, stable-baselines3 or gymnasium); the
emulator's ``twin`` physics mode is the one place that loads the MuJoCo twin, on request.
"""

from admitgym.hardware.estimate import ForceEstimator, dead_zone
from admitgym.hardware.gravity import GravityModel, gravity_torques

__all__ = ["ForceEstimator", "GravityModel", "dead_zone", "gravity_torques"]
