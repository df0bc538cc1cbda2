"""The one Pareto-front helper: which points are non-dominated (every coordinate minimised), by Optuna.

It puts the points into an in-memory multi-objective ``optuna`` study and reads ``study.best_trials``, so the
project has one definition of the front (Optuna's) for its studies and for any table of points.
"""

from __future__ import annotations

import numpy as np


def pareto_indices(points: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated rows of ``points`` (n, k), every column minimised, sorted by the first
    column (then the second). Duplicated non-dominated points are all kept."""
    import optuna

    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] < 2:
        raise ValueError(f"points must have shape (n, k >= 2), got {pts.shape}")
    keep = np.flatnonzero(np.all(np.isfinite(pts), axis=1))
    if keep.size == 0:
        return np.zeros(0, dtype=int)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(directions=["minimize"] * pts.shape[1])
    study.add_trials([optuna.trial.create_trial(values=[float(v) for v in pts[i]]) for i in keep])
    front = keep[[t.number for t in study.best_trials]]
    order = np.lexsort((pts[front, 1], pts[front, 0]))
    return front[order].astype(int)
