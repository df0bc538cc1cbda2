# admitgym limiter profile: eq. (28) parameters per controlled joint, for `admitgym run`.
# Units are listed under `units`. Validate with `admitgym evaluate --profile THIS_FILE`.
schema_version: 1
robot: ur3e
description: The paper's Table 1 (hand-tuned), T = 2 ms, A* = 5 rad/s^2, F = 6 Nm (Experiment II).
variant: cP
T: 0.002
joints: [0]
limiter:
  M: [0.0625]
  B: [0.5]
  K: [1.0]
  V: [1.5]
  A: [5.0]
  J: [300.0]
  P: [0.015]
  H: [3000.0]
  Js: [500.0]
  Jy: [30.0]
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
provenance: {source: paper Table 1 and section 4.3 (Experiment II)}
evaluation: {}
