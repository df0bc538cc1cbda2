# Experiment III (paper, section 4.4; Fig. 10, Table 4): moved by hand with 6-DOF control.
# All six joints, K = 0 (mass-damper), F = (4, 6, 3, 1, 0.5, 0.4) Nm. The hand guides the end effector round
# a horizontal circle (radius 8 cm, two laps) for 13 s. Statistic: std of the 15 Hz high-pass filtered f_c
# per joint from t = 0 to 13 s. The person guides with a firm (co-contracted) arm: 3000 N/m and 50 N s/m in
# translation between the anchor and the 1.5 kg hand mass, the palm between hand and flange, and 30 Nm/rad and
# 3 Nm s/rad in rotation (a softer grip lets the light joint-space admittances wander, see docs/twin.md).
name: circle
duration: 13.0
robot:
  q0: [0.0, -1.6, 1.6, -1.57, -1.57, 0.0]
controller:
  joints: [0, 1, 2, 3, 4, 5]
  K: 0.0
  pd_rate: 0.0
sensor:
  dead_zone: [4.0, 6.0, 3.0, 1.0, 0.5, 0.4]
world:
  pole: false
  hand:
    path: circle
    t_attach: 0.0
    mass: 1.5
    stiffness: 3000.0
    damping: 50.0
    rot_stiffness: 30.0
    rot_damping: 3.0
    circle_radius: 0.08
    circle_period: 6.5
metrics:
  window: [0.0, 13.0]
