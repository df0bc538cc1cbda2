"""The one Pareto-front helper: the non-dominated rows, every column minimised."""

from __future__ import annotations

import numpy as np
import pytest

from admitgym.studies.pareto import pareto_indices


def test_pareto_helper_keeps_the_non_dominated_points():
    pts = np.array([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0], [2.5, 2.5], [1.0, 3.0], [np.nan, 0.0]])
    assert pareto_indices(pts).tolist() == [0, 4, 1, 2]


def test_three_objectives_no_finite_point_and_a_bad_shape():
    pts = np.array([[1.0, 1.0, 5.0], [2.0, 2.0, 1.0], [2.0, 2.0, 6.0]])
    assert pareto_indices(pts).tolist() == [0, 1]  # the third is dominated by the first on every column
    assert pareto_indices(np.full((3, 2), np.inf)).tolist() == []
    with pytest.raises(ValueError, match="shape"):
        pareto_indices(np.ones(4))
