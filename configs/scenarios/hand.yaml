# Experiment I (paper, section 4.2; Fig. 7(a), Fig. 8, Table 2): moved by hand.
# Joint 0 only, p_d = 0 throughout, F = 28 Nm. The hand takes the end effector at 0.5 s and pushes it along
# the +q0 tangent at 5 cm/s (period A), grasps and holds it still from 2.0 s (period B), lets go at 4.0 s; the arm then
# returns to p_d. The person is a hand mass (1.5 kg) held to the flange by the palm, driven by the arm's
# impedance towards an anchor: 2000 N/m and 40 N s/m while pushing, 3000 N/m and 50 N s/m while holding
# (co-contracted); published human-arm ranges in admitgym/sim/world.py and configs/twin/ensemble.yaml.
# Pose: wrist 2 at 0, so that the push loads joint 0 and no wrist. Statistics over period B, from 0.5 s after the grasp (the hand needs that long to stop
# the arm; the stopping transient is not the holding vibration of Table 2) to 4.0 s.
name: hand
duration: 5.0
robot:
  q0: [0.0, -1.6, 1.6, -1.57, 0.0, 0.0]
controller:
  joints: [0]
  pd_start: 0.0
  pd_rate: 0.0
sensor:
  dead_zone: [28.0, 28.0, 28.0, 28.0, 28.0, 28.0]
world:
  pole: false
  hand:
    path: push_hold_release
    t_attach: 0.5
    t_push_end: 2.0
    t_hold_end: 4.0
    push_speed: 0.05
    mass: 1.5
    stiffness: 2000.0
    damping: 40.0
    grasp_stiffness: 3000.0
    grasp_damping: 50.0
    palm_stiffness: 20000.0
    palm_damping: 100.0
    # a push and a grasp of the flange, no turning grip: the other joints are held by their servos, and a
    # rotational spring about the vertical would add to the grasp's stiffness on joint 0 (see docs/twin.md)
    rot_stiffness: 0.0
    rot_damping: 0.0
metrics:
  window: [2.5, 4.0]
