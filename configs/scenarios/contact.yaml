# Experiment II (paper, section 4.3; Fig. 7(b), Fig. 9, Table 3): contact with a rigid pole.
# Joint 0 only. p_d = -2.67 rad, from t = 1 s it moves at -0.01 rad/s; the end effector meets the pole fixed
# to the base at about t = 1.58 s (joint 0 at -2.67 - 0.58 * 0.01 = -2.6758 rad). F = 6 Nm. Statistics from
# contact to t = 4 s.
name: contact
duration: 4.0
robot:
  q0: [-2.67, -1.6, 1.6, -1.57, -1.57, 0.0]
controller:
  joints: [0]
  pd_start: -2.67
  pd_t0: 1.0
  pd_rate: -0.01
sensor:
  dead_zone: [6.0, 6.0, 6.0, 6.0, 6.0, 6.0]
world:
  pole: true
  contact_angle: -2.6758
metrics:
  window: [null, 4.0]
