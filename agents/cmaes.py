"""CMA-ES (the ``cma`` package, ask/tell) over the 4-D action box, maximising the episode reward.

Common random numbers: each generation draws ``cmaes.repeats`` contexts from the training set and every
candidate of the generation is scored on those same contexts (mean reward), so the ranking CMA-ES learns from
compares parameter sets, not lucky against unlucky contexts (the reward's spread across contexts is larger
than its spread across good parameter sets). The search starts at Table 1's action (``cmaes.x0: table1``) or
the box centre with step size ``cmaes.sigma0`` (capped at ``cmaes.maxstd``) and population ``cmaes.popsize``,
bounded to [-1, 1]^4.

``best``: the last ``k = max(1, min(popsize, episodes // 10))`` episodes of the budget evaluate the final
distribution mean (CMA-ES's estimate of the optimum, less biased by lucky contexts than the best single
candidate); best.json holds that mean and its mean reward over those episodes. The best-seen candidate is
recorded under ``best_seen`` for reference.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from agents.common import EpisodeRunner, context_sampler, table1_action, write_best


def run(cfg: dict[str, Any], out: Path, episodes: int, seed: int, progress: bool = True) -> dict[str, Any]:
    import cma

    c = cfg["cmaes"]
    repeats, popsize = int(c["repeats"]), int(c["popsize"])
    x0 = table1_action() if c["x0"] == "table1" else np.zeros(4) if c["x0"] == "center" else np.asarray(c["x0"])
    x0 = np.clip(np.asarray(x0, dtype=float), -0.95, 0.95)
    final_k = max(1, min(popsize, episodes // 10))
    es = cma.CMAEvolutionStrategy(
        x0.tolist(),
        float(c["sigma0"]),
        {
            "bounds": [-1.0, 1.0],
            "popsize": popsize,
            "seed": int(seed) + 1,
            "verbose": -9,
            "maxstd": float(c["maxstd"]),  # the reward is jagged across contexts: keep the search from diverging
        },
    )
    runner = EpisodeRunner(cfg, out, seed, episodes, progress)
    contexts = context_sampler(cfg)
    ctx_rng = np.random.default_rng([int(seed), 7919])
    best_seen: tuple[float, np.ndarray] | None = None
    generations = 0
    try:
        while runner.left - final_k >= 1:
            xs = es.ask()
            room = runner.left - final_k
            n_eval = min(len(xs), room // repeats) if room >= repeats else 1
            reps = repeats if room >= repeats else room
            gen_ctx = [contexts.sample(ctx_rng) for _ in range(reps)]
            results = runner.run_many([x for x in xs[:n_eval] for _ in range(reps)], gen_ctx * n_eval)
            scores = [float(np.mean([r for r, _ in results[j * reps : (j + 1) * reps]])) for j in range(n_eval)]
            for x, score in zip(xs, scores):
                if best_seen is None or score > best_seen[0]:
                    best_seen = (score, np.asarray(x, dtype=float))
            if len(scores) == len(xs):
                es.tell(xs, [-v for v in scores])
                generations += 1
        mean_x = np.clip(np.asarray(es.result.xfavorite, dtype=float), -1.0, 1.0)  # in the box, not genotype
        infos = [info for _, info in runner.run_many([mean_x] * runner.left)]
    finally:
        runner.close()
    return write_best(
        out,
        "cmaes",
        mean_x,
        float(np.mean([i["reward"] for i in infos])),
        n_episodes=len(infos),
        vibration_ratio=float(np.mean([i["vibration_ratio"] for i in infos])),
        responsiveness_ratio=float(np.mean([i["responsiveness_ratio"] for i in infos])),
        generations=generations,
        sigma=float(es.sigma),
        best_seen=None if best_seen is None else {"reward": best_seen[0], "action": best_seen[1].tolist()},
        selection=f"final distribution mean, re-evaluated on the last {len(infos)} episodes",
    )
