"""Random search: actions drawn from the box, each scored on ``random.repeats`` episodes.

``random.center: null`` (default) draws uniformly from the box; ``table1`` (or four numbers) draws from a normal
distribution of std ``random.radius`` around that action, clipped to the box: a local search. With
``random.common: true`` every candidate is scored on the same ``repeats`` contexts, drawn once (common random
numbers: candidates are compared on equal terms, not lucky against unlucky contexts).

The first candidate is Table 1 itself (so the search can only report a set at least as good as the paper's on
its own draws). ``best`` is the candidate with the highest mean reward over its episodes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from agents.common import EpisodeRunner, context_sampler, table1_action, write_best


def run(cfg: dict[str, Any], out: Path, episodes: int, seed: int, progress: bool = True) -> dict[str, Any]:
    repeats = int(cfg["random"]["repeats"])
    rng = np.random.default_rng(seed)
    runner = EpisodeRunner(cfg, out, seed, episodes, progress)
    best: tuple[float, np.ndarray, list] | None = None
    n_cand = -(-episodes // repeats)
    center = cfg["random"].get("center")
    if center is None:
        candidates = [table1_action()] + [rng.uniform(-1.0, 1.0, 4) for _ in range(n_cand - 1)]
    else:
        c0 = table1_action() if center == "table1" else np.asarray(center, dtype=float)
        radius = float(cfg["random"]["radius"])
        candidates = [table1_action()] + [np.clip(c0 + rng.normal(0.0, radius, 4), -1, 1) for _ in range(n_cand - 1)]
    common = None
    if cfg["random"].get("common"):
        ctx_rng = np.random.default_rng([int(seed), 104729])
        sampler = context_sampler(cfg)
        common = [sampler.sample(ctx_rng) for _ in range(repeats)]
    per_batch = max(1, runner.n_envs)
    try:
        for k in range(0, n_cand, per_batch):
            group = candidates[k : k + per_batch]
            results = runner.run_many(
                [a for a in group for _ in range(repeats)], None if common is None else common * len(group)
            )
            for j, action in enumerate(group):
                infos = [info for _, info in results[j * repeats : (j + 1) * repeats]]
                if not infos:
                    break
                mean = float(np.mean([i["reward"] for i in infos]))
                if best is None or mean > best[0]:
                    best = (mean, action, infos)
    finally:
        runner.close()
    mean, action, infos = best
    return write_best(
        out,
        "random",
        action,
        mean,
        n_episodes=len(infos),
        vibration_ratio=float(np.mean([i["vibration_ratio"] for i in infos])),
        responsiveness_ratio=float(np.mean([i["responsiveness_ratio"] for i in infos])),
        selection="best mean reward among the candidates ("
        + ("all on the same contexts)" if common is not None else "each on its own episodes)"),
    )
