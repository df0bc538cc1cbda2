# A two-mode (free motion / contact) scheduled limiter, tuned with the constrained multi-objective tuner:
#   admitgym tune --method optuna --config configs/train/two-mode.yaml --out runs/two-mode
# Both sets (J, Js, Jy, H each, P shared) and the switching rule (threshold_on, threshold_off, dwell) are
# searched together (agents/study_space.py). Objectives: contact vibration and hand-guiding lag, each a
# ratio to Table 1 on the same episodes; constraints: no extra contact loss or torque-cap tick, eq. (32), and
# the verdict's margins (contact response and impact <= 1.10, hand vibration <= 1) on the study's contexts.
# Every trial runs the same 16 training contexts (8 contact, 8 hand, each on one of the 8 training twins).
# response_bound 1.0, below the verdict's 1.10: a study drives its front onto the constraints' boundaries, where
# a few training contexts' estimates are most often optimistic. (A first study at 1.10 on 12 contexts chose a
# schedule with 1.085 [1.054, 1.117] of Table 1's contact force IAE on the held-out grid, beyond the margin.)
seed: 0
episodes: 2800
n_envs: 2
env:
  context_set: train
  scenarios: [contact, hand]
  episode_overrides:            # the full scenarios: the windows the evaluation scores
    contact: {duration: 4.0}
    hand: {duration: 5.0}
optuna:
  schedule: two_mode
  sampler: tpe                  # 11 dimensions, about 170 trials: TPE learns from fewer trials than NSGA-II
  contexts: 16
  response_bound: 1.0
  batch: 4
selection:
  top: 4
  contexts: 8
