# The tuning map: how vibration, responsiveness and contact loss depend on J, Js, Jy, H, the dead time and the
# contact stiffness, on the contact scenario (Experiment II).
#   admitgym sweep --config configs/sweep/map.yaml --out runs/map      (add --address auto on a cluster)
#   admitgym report --sweep runs/map
# Grid 1: random search over the whole parameter box for each of 3 x 3 (dead time, stiffness class) contexts,
# 4 seeds each: 36 trials x 60 episodes, every episode a point of the map. Grid 2: CMA-ES and PPO seeds on the
# full training set, the tuned profiles the map is compared with. About 6000 simulated episodes: an hour on
# 2 cores, minutes on a cluster.
name: map
train:
  episodes: 60
  n_envs: 1                       # one process per trial: the sweep parallelises across trials
  env:
    context_set: train
    scenarios: [contact]
    episode_overrides: {contact: {duration: 4.0}}
  random: {repeats: 1}
  cmaes: {sigma0: 0.3, popsize: 8, repeats: 2}
grid:
  - method: [random]
    seed: {range: [0, 4]}
    context.dead_time: [0.004, 0.006, 0.008]
    context.stiffness_class: [soft, medium, stiff]
  - method: [cmaes]
    seed: {range: [0, 3]}
    episodes: [400]
  - method: [ppo]
    seed: {range: [0, 3]}
    episodes: [800]
    n_envs: [2]                   # PPO steps 2 environments in subprocesses: its trials take 2 CPUs
evaluation:
  scenarios: [contact]
  episodes: 6
  contexts: heldout
  seed: 1000
  overrides: {duration: 4.0}
resources: {num_cpus: null}     # CPUs per trial: its n_envs
failures: {max_retries: 1, on_failure: skip}
