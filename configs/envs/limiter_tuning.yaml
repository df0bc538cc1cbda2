# Domain randomisation of admitgym/LimiterTuning-v0: the episode's context, drawn at reset(seed=...).
# Each context variable is a list of values drawn uniformly (so reference rollouts can be cached), chosen
# so that the held-out sets lie outside the training draws: `heldout` between the training values, `extrapolate`
# beyond their range. Units: s, Hz, N/m, kg.
scenarios: [contact, hand]          # which scenario an episode runs (drawn uniformly)
# The unknowns the agent cannot observe (friction, gear, armature, pole mode, noise, hand impedance): each
# episode runs on one of `twins` twins drawn (seed `seed`) from the ranges of the ensemble that
# `admitgym reproduce --ensemble` reports the paper's claims over, so tuning sees the same uncertainty.
# The context's own keys (dead time, servo, pole stiffness, payload) are never drawn. twins: 0 turns it off.
unknowns: {config: configs/twin/ensemble.yaml, twins: 8, seed: 0, heldout_twins: 16, heldout_seed: 1}
# Training rollouts at the scenarios' full lengths, so the reward scores the same windows as the evaluation
# (a contact cut at 3 s had no steady window and half its vibration window). The circle is shortened.
episode_overrides:
  contact: {duration: 4.0}
  hand: {duration: 5.0}
  circle: {duration: 6.0}
contexts:
  # The observed context (what a person can measure on their arm) spans the ensemble's ranges
  # (configs/twin/ensemble.yaml): dead time 4-8 ms, PD frequency 15-40 Hz, pole stiffness 3e4-5e5 N/m.
  train:
    dead_time: [0.004, 0.005, 0.006, 0.007, 0.008]     # s, speedJ dead time
    bandwidth_hz: [15.0, 20.0, 25.0, 30.0, 40.0]       # Hz, the servo PD's natural frequency (servo.pd_frequency_hz)
    stiffness_class:                                   # N/m, the pole's stiffness, by class
      soft: [30000.0, 50000.0]
      medium: [80000.0, 120000.0]
      stiff: [200000.0, 300000.0, 500000.0]
    payload: [0.0, 0.5, 1.0]                           # kg at the flange
  heldout:            # values never drawn in training, inside its range: the acceptance test of a profile
    dead_time: [0.0045, 0.0055, 0.0065, 0.0075]
    bandwidth_hz: [17.5, 22.0, 27.0, 35.0]
    stiffness_class:
      soft: [40000.0]
      medium: [100000.0]
      stiff: [250000.0, 400000.0]
    payload: [0.25, 0.75]
  extrapolate:        # outside the training range: longer dead times, other servos, harder contacts
    dead_time: [0.003, 0.0095, 0.011]
    bandwidth_hz: [12.0, 50.0]
    stiffness_class:
      soft: [20000.0]
      medium: [150000.0]
      stiff: [700000.0]
    payload: [1.5]
