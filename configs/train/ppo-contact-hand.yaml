# PPO on contact and hand guidance, 6000 episodes (about 6 minutes on 2 cores): a context -> profile policy.
#   admitgym train --config configs/train/ppo-contact-hand.yaml --out runs/ppo-contact-hand
#   admitgym export --run runs/ppo-contact-hand --out contact.yaml --context scenario=contact
algo: ppo
seed: 0
episodes: 6000
n_envs: 2
checkpoint_every: 500
env:
  context_set: train
  scenarios: [contact, hand]
  weights: {vibration: 1.0, responsiveness: 1.5, contact_loss: 1.0, violation: 1.0}
  episode_overrides:
    contact: {duration: 4.0}
    hand: {duration: 5.0}
ppo:
  n_steps: 64
  batch_size: 64
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.0
  log_std_init: -0.5
