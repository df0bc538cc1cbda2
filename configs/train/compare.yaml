# `admitgym compare --config configs/train/compare.yaml`: every tuner x 3 seeds at the same budget, each
# result re-scored on the held-out grid (128 contact + 32 hand contexts x 5 replicates) against Table 1.
# About 30-45 minutes on 2 cores (docs/tuning.md, "Comparing tuners", has the measured time).
tuners: [ppo, sac, random, cmaes, optuna]
seeds: [0, 1, 2]
budget: 600                     # simulated episodes per (tuner, seed): search, Table 1 references, selection
                                # (the table shows each run's split as search/ref/sel)
workers: 2                      # processes for the held-out rollouts
heldout:
  seeds: 5                      # replicates per held-out context (distinct held-out twins per context, own noise seeds)
  contexts: null                # null: the whole held-out grid
train:                          # one training config for every tuner (agents.load_config keys)
  n_envs: 2
  checkpoint_every: 100         # PPO/SAC: a saved policy (a selection candidate) every 100 steps
  env:
    context_set: train
    scenarios: [contact, hand]
    action_space: wide          # the tuners' one search space (admitgym/envs/space.py): Table 1 interior
    episode_overrides:          # the full scenarios: training scores the windows the held-out re-score scores
      contact: {duration: 4.0}
      hand: {duration: 5.0}
  selection: {top: 4, contexts: 8}   # agents/selection.py: 8 x (4 + 1) = 40 episodes of every budget
  ppo: {n_steps: 32, batch_size: 32, n_epochs: 10, learning_rate: 0.0003, gamma: 0.0, log_std_init: -0.5}
  sac: {learning_starts: 64, batch_size: 64, gamma: 0.0}
  random: {repeats: 2, common: false}
  cmaes: {sigma0: 0.3, popsize: 8, repeats: 4, x0: table1}
  optuna: {sampler: nsga2, population: 16, contexts: 8, batch: 4}
