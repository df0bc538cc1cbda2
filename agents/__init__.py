"""Tuners of the jerk limiter on ``admitgym/LimiterTuning-v0``: random search, CMA-ES, PPO, SAC and Optuna.

All methods use the same environment, reward, search space (:mod:`admitgym.envs.space`) and budget of
simulated episodes, every one counted (their own episodes, Table 1's reference rollouts and the selection's;
best.json's ``budget``), one selection rule (:mod:`agents.selection`), and write the same run directory
(:mod:`agents.run_files`, :mod:`agents.history`) from the same training config (:mod:`agents.train_config`).
Evaluating what they found: :mod:`admitgym.evaluation`; comparing them: :mod:`admitgym.studies.compare`
(``admitgym compare``).

    >>> import agents
    >>> best = agents.tune("cmaes", agents.load_config("configs/train/quick.yaml"), Path("runs/cma"))
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

from admitgym.configio import config_hash
from agents.run_files import RunRecord
from agents.seeding import seed_everything
from agents.train_config import METHODS, load_config, validate_config

__all__ = ["METHODS", "config_hash", "load_config", "tune", "validate_config"]


def tune(
    method: str,
    config: Mapping[str, Any] | str | Path | None,
    out: Path,
    episodes: int | None = None,
    seed: int | None = None,
    resume: bool = False,
    progress: bool = True,
    storage: str | None = None,
) -> dict[str, Any]:
    """Run one tuning method into ``out``; return the content of its best.json.

    ``config``: a training config mapping (validated, defaults filled in) or a path; ``episodes`` and ``seed``
    override the config's. ``storage`` (Optuna: an RDB URL) replaces the study's SQLite file. ``resume``
    continues an interrupted PPO/SAC run from its newest checkpoint (random search and CMA-ES are cheap and
    restart; an Optuna study resumes from its storage).
    """
    if method not in METHODS:
        from admitgym.errors import ConfigError

        raise ConfigError(f"method: must be one of {list(METHODS)}, got {method!r}")
    cfg = load_config(config)
    if episodes is not None:
        if int(episodes) < 1:
            from admitgym.errors import ConfigError

            raise ConfigError(f"episodes: must be >= 1, got {episodes}")
        cfg["episodes"] = int(episodes)
    if seed is not None:
        cfg["seed"] = int(seed)
    if method in ("ppo", "sac"):
        cfg["algo"] = method
    if cfg["env"].get("per_joint") and method in ("random", "optuna"):
        from admitgym.errors import ConfigError

        raise ConfigError(
            f"env.per_joint: the {method} tuner searches one parameter set; use cmaes, ppo or sac for one set per joint"
        )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    seed_everything(cfg["seed"])
    record = RunRecord(out, method, cfg, cfg["seed"], cfg["episodes"])
    if method == "random":
        from agents import random_search

        best = random_search.run(cfg, out, cfg["episodes"], cfg["seed"], progress)
    elif method == "optuna":
        from agents import optuna_tuner

        best = optuna_tuner.run(cfg, out, cfg["episodes"], cfg["seed"], progress, storage=storage)
    elif method == "cmaes":
        from agents import cmaes

        best = cmaes.run(cfg, out, cfg["episodes"], cfg["seed"], progress)
    else:
        from agents import sb3

        best = sb3.run(method, cfg, out, cfg["episodes"], cfg["seed"], resume=resume, progress=progress)
    record.finish(resumed=resume and method in ("ppo", "sac"))
    return best
