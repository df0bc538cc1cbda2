"""seed_everything: one seed fixes Python's, NumPy's global and torch's draws."""

from __future__ import annotations

import random

import numpy as np
import torch

from agents.seeding import seed_everything


def _draws() -> tuple[float, float, float]:
    return random.random(), float(np.random.rand()), float(torch.rand(1))  # noqa: NPY002


def test_the_same_seed_gives_the_same_draws_and_another_seed_others():
    seed_everything(7)
    first = _draws()
    seed_everything(7)
    assert _draws() == first
    seed_everything(8)
    assert all(a != b for a, b in zip(_draws(), first))


def test_a_seed_beyond_32_bits_seeds_numpy_modulo_2_32():
    seed_everything(7)
    expected = float(np.random.rand())  # noqa: NPY002
    seed_everything(2**32 + 7)
    assert float(np.random.rand()) == expected  # noqa: NPY002
