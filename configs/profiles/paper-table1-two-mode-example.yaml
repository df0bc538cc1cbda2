# EXAMPLE two-mode (scheduled limiter) profile: NOT a tuned profile. It shows the schema version 2 format
# and runs on the emulator; tune the sets and levels for your arm and task before relying on it.
#
# set 0, free_motion: Table 1 with a faster jerk limiter: J = 1000, Js = 2000, Jy = 100 rad/s^3, H = 200 1/s
#   (eq. (32): P = 0.015 s >= A/J - T = 0.003 s and H = 200 >= 1/P = 66.7 1/s). At a = 0 its jerk bound
#   (28j) is min(J, Js/(1+HT)) = 1000 rad/s^3 against Table 1's 500/7 = 71 rad/s^3, and it stays
#   >= (Js - H A)/(1+HT) = 714 rad/s^3 up to a = A, where Table 1's falls to Jy = 30 rad/s^3.
# set 1, contact: the paper's Table 1 (J = 300, Js = 500, Jy = 30 rad/s^3, H = 3000 1/s).
# Switching, per joint on |f| (the force estimate after the 6 Nm dead zone): up to contact above 0.5 Nm, back
#   below 0.2 Nm, no switch within 50 steps (100 ms) of the last one. In the twin's contact scenario |f| in
#   contact reaches 0.7-1.3 Nm; under the hand scenario it reaches 2-3 Nm too, so with |f| alone hand guiding
#   also selects the contact set: these levels are a demonstration, not a tuning.
# admitgym limiter profile: eq. (28) parameters per controlled joint, for `admitgym run`.
# Units are listed under `units`. Validate with `admitgym evaluate --profile THIS_FILE`.
schema_version: 2
robot: ur3e
description: 'Example two-mode profile (not tuned): a more responsive free-motion set below |f| = 0.2
  Nm, the paper''s Table 1 in contact above |f| = 0.5 Nm, 100 ms dwell.'
variant: cP
T: 0.002
joints: [0]
schedule:
  dwell: 50
  threshold_on:
  - [0.5]
  threshold_off:
  - [0.2]
  sets:
  - name: free_motion
    limiter:
      M: [0.0625]
      B: [0.5]
      K: [1.0]
      V: [1.5]
      A: [5.0]
      J: [1000.0]
      P: [0.015]
      H: [200.0]
      Js: [2000.0]
      Jy: [100.0]
  - name: contact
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
  tracking_error: rad, excursion: rad, max_force_bias: Nm, threshold_on: Nm, threshold_off: Nm, dwell: steps
    of T}
provenance: {source: 'example: contact set = paper Table 1; free-motion set = Table 1 with J = 1000, Js
    = 2000, Jy = 100 rad/s^3, H = 200 1/s (eq. (32) holds for P = 0.015 s); levels and dwell hand-picked,
    not tuned'}
evaluation: {}
