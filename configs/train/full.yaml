# Full training: a real budget (about an hour on 2 cores at the environment config's episode durations).
algo: ppo
seed: 0
episodes: 20000
n_envs: 2
checkpoint_every: 1000
env:
  context_set: train
  scenarios: [contact, hand]
ppo:
  n_steps: 128                  # per environment: 256 episodes per update
  batch_size: 64
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.0                    # one-step episodes: the return is the reward whatever gamma is
  log_std_init: -0.5
sac:
  learning_starts: 500
  gamma: 0.0
cmaes:
  sigma0: 0.3
  popsize: 12
  repeats: 2
