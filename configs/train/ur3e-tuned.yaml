# The run behind configs/profiles/ur3e-tuned.yaml (see the README, "The tuned profile"): a profile for contact
# tasks (the paper's Experiment II), where the dead time makes the arm vibrate and bounce. Random search over
# the whole (J, Js, Jy, H) box, every candidate scored on the same 8 training contexts (common random numbers);
# the best mean reward wins (candidate 0 is Table 1, so it can only beat or equal it on those contexts).
#   admitgym tune --method random --config configs/train/ur3e-tuned.yaml --out runs/ur3e-tuned
#   admitgym export --run runs/ur3e-tuned --out configs/profiles/ur3e-tuned.yaml
# Over both contact and hand guidance Table 1 lies on the vibration-responsiveness front (README), so a
# profile for both is Table 1; this one trades hand-guiding responsiveness for quieter, bounce-free contact.
algo: ppo
seed: 0
episodes: 1200
n_envs: 2
env:
  context_set: train
  scenarios: [contact]
  weights: {vibration: 1.0, responsiveness: 1.0, contact_loss: 1.0, violation: 1.0}
  episode_overrides:
    contact: {duration: 4.0}
random:
  repeats: 8
  common: true
