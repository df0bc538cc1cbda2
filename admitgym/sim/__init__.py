"""The UR3e digital twin in MuJoCo: model, speedJ servo, force estimate eq. (38), world, scenarios, metrics.

Public names: :func:`load_model`, :class:`Twin`, :func:`force_estimate`, :func:`load_scenario`,
:class:`Scenario`, :func:`run_scenario`, :func:`run_batch` (many robots in lockstep), :class:`Rollout`,
:func:`evaluate_rollout`, and the :mod:`metrics` module.
"""

from admitgym.sim import metrics
from admitgym.sim.batch import run_batch
from admitgym.sim.force import PAPER_TORQUE_CONSTANTS, dead_zone, force_estimate
from admitgym.sim.metrics import evaluate_rollout
from admitgym.sim.model import build_mjcf, load_model
from admitgym.sim.rollout import Rollout, run_scenario
from admitgym.sim.scenario import DEFAULTS, Scenario, load_scenario, make_scenario
from admitgym.sim.servo import ServoParams, SpeedJServo
from admitgym.sim.twin import Twin

__all__ = [
    "DEFAULTS", "PAPER_TORQUE_CONSTANTS", "Rollout", "Scenario", "ServoParams", "SpeedJServo", "Twin",
    "build_mjcf", "dead_zone", "evaluate_rollout", "force_estimate", "load_model", "load_scenario",
    "make_scenario", "metrics", "run_batch", "run_scenario",
]  # fmt: skip
