# One limiter set per joint for the six-joint circle (Experiment III, Table 4): CMA-ES over 24 numbers
# (J, Jy, H, Js of each joint on the tuners' wide space, Table 1 on every joint as the start point), every
# candidate of a generation scored on the same 3 drawn circle contexts (common random numbers), IPOP restarts.
# The reward judges each joint on its own (the mean over joints of each joint's log-ratio to Table 1, hinges on
# each joint's vibration and lag error): admitgym/envs/scoring.py reward_terms.
#   admitgym tune --method cmaes --config configs/train/circle-per-joint.yaml --out runs/circle
#   admitgym export --run runs/circle --out my-circle.yaml      (evaluates it per joint on the held-out circle grid)
seed: 0
episodes: 3200
n_envs: 2
env:
  scenarios: [circle]
  per_joint: true
  # The reward of the verdict's rule 6: vibration down on every joint (each joint's vibration held at Table 1's
  # by a hinge of weight 10, so a shoulder's gain cannot buy a wrist's loss), each joint's lag error held at
  # Table 1's by the response hinge (weight 10); both hinges at margin 0 (response_margin): the verdict allows
  # 10 % on the held-out interval's upper bound, and a tuner held at 10 % on its training draws lands beyond
  # it, as run 2 did; and
  # no reward for a lag below Table 1's (responsiveness 0: run 1, with weight 1 and no vibration hinge, bought
  # 20-50x less wrist lag with 1.3-2x the wrist vibration); every torque-cap tick costs 10/50; the circle at
  # its full 13 s, the window the evaluation scores (docs/circle-per-joint.md has all three runs).
  weights: {vibration: 1.0, responsiveness: 0.0, contact_loss: 1.0, violation: 10.0, joint_vibration_hinge: 10.0,
            response_margin: 0.0}
  episode_overrides:
    circle: {duration: 13.0}
cmaes:
  sigma0: 0.3
  popsize: 16
  repeats: 3
  restarts: 2
selection:
  top: 4
  contexts: 8
