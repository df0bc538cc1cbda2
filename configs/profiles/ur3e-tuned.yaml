# admitgym limiter profile: eq. (28) parameters per controlled joint, for `admitgym run`.
# Units are listed under `units`. Validate with `admitgym evaluate --profile THIS_FILE`.
schema_version: 1
robot: ur3e
description: 'Tuned by admitgym for contact: best parameters of a random search (runs/ur3e-tuned, code
  0.1.0+gb2f556ddf411, the earlier reward). Its figures at this code: `admitgym evaluate --profile
  configs/profiles/ur3e-tuned.yaml --scenario contact` (and hand), which also prints the verdict for its declared
  use (contact).'
variant: cP
T: 0.002
joints: [0]
limiter:
  M: [0.0625]
  B: [0.5]
  K: [1.0]
  V: [1.5]
  A: [5.0]
  J: [720.3901878317668]
  P: [0.015]
  H: [23288.504682880073]
  Js: [5428.42925533983]
  Jy: [10.3247199580061]
dead_zone: [6.0]
torque_constants: [18.0, 18.0, 9.5, 4.0, 4.0, 4.0]
speedj_acceleration: 5.0
safety:
  max_overruns: 10
  joint_limits:
  - [-6.283185307179586, 6.283185307179586]
  - [-6.283185307179586, 6.283185307179586]
  - [-6.283185307179586, 6.283185307179586]
  - [-6.283185307179586, 6.283185307179586]
  - [-6.283185307179586, 6.283185307179586]
  - [-6.283185307179586, 6.283185307179586]
  tracking_error: 0.1
  excursion: 0.5
  max_force_bias: 10.0
units: {M: kg m^2, B: Nm s/rad, K: Nm/rad, V: rad/s, A: rad/s^2, J: rad/s^3, P: s, H: 1/s, Js: rad/s^3,
  Jy: rad/s^3, T: s, dead_zone: Nm, torque_constants: Nm/A, speedj_acceleration: rad/s^2, joint_limits: rad,
  tracking_error: rad, excursion: rad, max_force_bias: Nm}
provenance:
  code_version: 0.1.0+gb2f556ddf411
  method: random
  run: runs/ur3e-tuned
  config:
    algo: ppo
    seed: 0
    episodes: 1200
    n_envs: 2
    checkpoint_every: 200
    env:
      config: null
      context_set: train
      scenarios: [contact]
      weights: {vibration: 1.0, responsiveness: 1.0, contact_loss: 1.0, violation: 1.0}
      episode_overrides:
        contact: {duration: 3.0}
      calibration: null
    ppo:
      n_steps: 32
      batch_size: 32
      n_epochs: 10
      learning_rate: 0.0003
      ent_coef: 0.0
      gamma: 0.0
      gae_lambda: 1.0
      clip_range: 0.2
      log_std_init: -0.5
      net_arch: [64, 64]
    sac:
      learning_rate: 0.0003
      batch_size: 64
      buffer_size: 100000
      learning_starts: 64
      train_freq: 1
      gradient_steps: 1
      gamma: 0.0
      tau: 0.005
      ent_coef: auto
      net_arch: [64, 64]
    random: {repeats: 8, center: null, radius: 0.2, common: true}
    cmaes: {sigma0: 0.3, popsize: 8, repeats: 1, x0: table1, maxstd: 0.5}
  config_hash: 329c4095499082edf52b38ed81a90a57707054aa7e6fb6ae5a0b96fe81f26973
  scenario_set:
    scenarios: [contact]
    context_set: train
  seed: 0
  context: null
  date: '2026-12-14T19:53:06+00:00'
