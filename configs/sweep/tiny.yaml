# A tiny sweep for the tests and a first try: 4 trials (random search and CMA-ES, 2 seeds), 4 episodes each,
# contact only with a 1.8 s episode, evaluated on 2 held-out contexts. A couple of minutes on 2 cores.
#   admitgym sweep --config configs/sweep/tiny.yaml --out runs/tiny
name: tiny
train:
  episodes: 4
  n_envs: 1                   # one process per trial: the sweep parallelises across trials
  env:
    scenarios: [contact]
    episode_overrides: {contact: {duration: 1.8}}
  cmaes: {popsize: 2}
grid:
  method: [random, cmaes]
  seed: [0, 1]
evaluation:
  scenarios: [contact]
  episodes: 2
  contexts: heldout
  seed: 1000
  overrides: {duration: 1.8}
resources: {num_cpus: 1}    # CPUs per trial (null: the trial's n_envs)
failures: {max_retries: 1, on_failure: skip}
