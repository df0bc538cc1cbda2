# Quick training: the README's main command. <= 5 minutes on 2 cores including start-up.
# One simulated episode = one environment step (a contextual bandit), so episodes = total_timesteps.
algo: ppo
seed: 0
episodes: 1200
n_envs: 2
checkpoint_every: 200
env:
  context_set: train
  scenarios: [contact, hand]
  episode_overrides:            # the full scenarios: training scores the windows the evaluation scores
    contact: {duration: 4.0}
    hand: {duration: 5.0}
ppo:
  n_steps: 32                   # per environment: 64 episodes per update
  batch_size: 32
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.0                    # one-step episodes: the return is the reward whatever gamma is
  log_std_init: -0.5
cmaes:
  sigma0: 0.3
  popsize: 8
