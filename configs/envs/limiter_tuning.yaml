# Domain randomisation of admitgym/LimiterTuning-v0: the episode's context, drawn at reset(seed=...).
# Each context variable is a list of values drawn uniformly (so reference rollouts can be cached), chosen
# so that the held-out sets lie outside the training draws: `heldout` between the training values, `extrapolate`
# beyond their range. Units: s, Hz, N/m, kg.
scenarios: [contact, hand]          # which scenario an episode runs (drawn uniformly)
# The unknowns the agent cannot observe (friction, gear, armature, pole mode, noise, hand impedance): each
# episode runs on one of `twins` twins drawn (seed `seed`) from the ranges of the ensemble that
# `admitgym reproduce --ensemble` reports the paper's claims over, so tuning sees the same uncertainty.
# The context's own keys (dead time, servo, pole stiffness, payload) are never drawn. twins: 0 turns it off.
unknowns: {config: configs/twin/ensemble.yaml, twins: 8, seed: 0}
# Shorter rollouts than the paper's, for training speed; evaluation uses the full scenarios.
episode_overrides:
  contact: {duration: 3.0}
  hand: {duration: 4.0}
  circle: {duration: 6.0}
contexts:
  train:
    dead_time: [0.004, 0.005, 0.006, 0.007, 0.008]     # s, speedJ dead time
    bandwidth_hz: [20.0, 25.0, 30.0]                   # Hz, joint servo bandwidth
    stiffness_class:                                   # N/m, pole contact stiffness, by class
      soft: [30000.0, 50000.0]
      medium: [80000.0, 120000.0]
      stiff: [200000.0, 300000.0]
    payload: [0.0, 0.5, 1.0]                           # kg at the flange
  heldout:            # values never drawn in training, inside its range: the acceptance test of a profile
    dead_time: [0.0035, 0.0055, 0.0065, 0.0075]
    bandwidth_hz: [22.0, 27.0]
    stiffness_class:
      soft: [40000.0]
      medium: [100000.0]
      stiff: [250000.0]
    payload: [0.25, 0.75]
  extrapolate:        # outside the training range: longer dead times, other servos, harder contacts
    dead_time: [0.003, 0.0095, 0.011]
    bandwidth_hz: [17.0, 35.0]
    stiffness_class:
      soft: [20000.0]
      medium: [150000.0]
      stiff: [400000.0]
    payload: [1.5]
