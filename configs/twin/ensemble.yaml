# The twin's unknowns: the range of each parameter the paper's UR3e may have had, for
# `admitgym reproduce --ensemble N` (every claim reported over N twins drawn from these ranges) and for
# `admitgym calibrate` (the same parameters fitted within the same ranges).
#
# Each entry: `key` a dotted scenario key (configs/scenarios/*.yaml, admitgym/sim/scenario.py DEFAULTS);
# `range` [lo, hi] in the key's units; `distribution` uniform or log-uniform (lo > 0);
# optional `joint` (a per-joint key: draw element `joint` only, the others keep the scenario's values);
# optional `scale: true` (the draw multiplies the scenario's value, every joint of a per-joint key);
# optional `multiple_of` (a number, or a dotted key such as physics.timestep: the draw is a multiple of it,
# uniform over the multiples in the range); `source`: where the range comes from, in one line.
# Adding a parameter (gear compliance, hand impedance, ...) is an entry here, no code.
schema_version: 1
kind: twin-ensemble
sampling: latin-hypercube   # latin-hypercube | random
parameters:
  - key: servo.dead_time
    range: [0.004, 0.008]   # s
    distribution: uniform
    multiple_of: physics.timestep
    source: "paper 4.1, Fig. 6(c, d): 'a time delay of approximately 6 ms between v and v_r'; +-2 ms = one 2 ms RTDE sample either side"
  - key: servo.bandwidth_hz   # the PD's natural frequency (to become servo.pd_frequency_hz)
    range: [15.0, 40.0]     # Hz
    distribution: log-uniform
    source: "UR publishes no servo gains; the shipped 25 Hz is a guess; issue 9 found 15 Hz (neither bounces) to 40 Hz (both bounce) plausible"
  - key: world.pole_stiffness
    range: [3.0e4, 5.0e5]   # N/m
    distribution: log-uniform
    source: "cantilever 3EI/L^3 of the 25 mm aluminium rod (E = 69 GPa, I = pi d^4/64): 3.2e4 N/m at L = 0.5 m to 5.0e5 N/m at L = 0.2 m; contact height not stated in the paper"
  - key: world.pole_damping
    range: [5.0, 300.0]     # N s/m
    distribution: log-uniform
    source: "b = 2 zeta sqrt(k m) with zeta 0.01-0.1 (bolted aluminium structure), m 0.2-1 kg, k as above: about 5-140 N s/m; widened to the shipped 100 x 3"
  - key: sensor.current_noise
    range: [0.003, 0.03]    # A, std of getActualCurrent's white noise
    distribution: log-uniform
    source: "guess: the shipped 0.01 A x/3; 0.01 A x k_t 18 Nm/A = 0.18 Nm on joint 0, below Table 3's cP f_c std 0.75 Nm"
  - key: robot.frictionloss
    joint: 0
    range: [0.5, 5.0]       # Nm, Coulomb friction of joint 0
    distribution: uniform
    source: "DESIGN.md: 'several Nm on the large joints' (Kovincic et al. UR5; Madsen et al. 2020), scaled down for the UR3e size-2 base joint; issue 9 probed 2 and 5 Nm; not identified"
  - key: robot.damping
    joint: 0
    range: [0.0, 3.0]       # Nm s/rad, viscous friction of joint 0
    distribution: uniform
    source: "guess, to be identified: no UR3e figure at hand; at the contact's ~0.01 rad/s it is a fraction of a Nm over the whole range"
  - key: robot.armature
    scale: true
    range: [0.5, 2.0]       # x the model's reflected rotor inertia, every joint
    distribution: log-uniform
    source: "admitgym/sim/model.py ARMATURE: rotor inertia x (~100:1)^2, an estimate; x/2 for the unknown rotor inertia and gear ratio"
