# One limiter set per joint for the six-joint circle (Experiment III, Table 4): CMA-ES over 24 numbers
# (J, Jy, H, Js of each joint on the tuners' wide space, Table 1 on every joint as the start point), every
# candidate of a generation scored on the same 3 drawn circle contexts (common random numbers), IPOP restarts.
# The reward judges each joint on its own (the mean over joints of each joint's log-ratio to Table 1, and each
# joint's lag error held within 10 % of Table 1's by the hinge): admitgym/envs/scoring.py reward_terms.
#   admitgym tune --method cmaes --config configs/train/circle-per-joint.yaml --out runs/circle
#   admitgym export --run runs/circle --out my-circle.yaml      (evaluates it per joint on the held-out circle grid)
seed: 0
episodes: 3200
n_envs: 2
env:
  scenarios: [circle]
  per_joint: true
cmaes:
  sigma0: 0.3
  popsize: 16
  repeats: 3
  restarts: 2
selection:
  top: 4
  contexts: 8
