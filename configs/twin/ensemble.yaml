# The twin's unknowns: the range of each parameter the paper's UR3e may have had, for
# `admitgym reproduce --ensemble N` (every claim reported over N twins drawn from these ranges) and for
# `admitgym calibrate` (the same parameters fitted within the same ranges).
#
# Each entry: `key` a dotted scenario key (configs/scenarios/*.yaml, admitgym/sim/scenario.py DEFAULTS);
# `range` [lo, hi] in the key's units; `distribution` uniform or log-uniform (lo > 0);
# optional `joint` (a per-joint key: draw element `joint` only, the others keep the scenario's values);
# optional `scale: true` (the draw multiplies the scenario's value, every joint of a per-joint key);
# optional `multiple_of` (a number, or a dotted key such as physics.timestep: the draw is a multiple of it,
# uniform over the multiples in the range); optional `calibrate: false` (`admitgym calibrate` holds it at the
# shipped value: neither Fig. 6 nor Table 3 sees it, so the fit cannot tell its value);
# `source`: where the range comes from, in one line.
# Adding a parameter (gear compliance, hand impedance, ...) is an entry here, no code.
schema_version: 1
kind: twin-ensemble
sampling: latin-hypercube   # latin-hypercube | random
# `admitgym reproduce --ensemble`: how the claims count a bounce, and when a twin is physically unstable
# (admitgym/sim/ensemble.py; docs/twin.md "Conclusions over the unknowns"). `admitgym calibrate` ignores both.
claims:
  bounce_min_gap: 0.010     # s: a bounce is a separation of at least this long after first contact (5 ticks
                            # at 500 Hz; shorter gaps are the chatter of a held contact); --min-gap overrides
validity:                   # a run failing any of these makes its twin physically unstable (left out, listed)
  max_saturated_fraction: 0.05  # of the ticks with any joint's motor torque at its cap
  anchor_distance_radii: 3.0    # circle: mean |end effector - hand anchor| above 3 circle radii ...
  anchor_distance_floor: 0.10   # ... and above 0.10 m (the nominal twin: about 0.02 m)
  max_hand_force: 300.0         # N, the largest hand force of a run (the nominal twin: about 90 N)
parameters:
  - key: servo.dead_time
    range: [0.004, 0.008]   # s
    distribution: uniform
    multiple_of: physics.timestep
    source: "paper 4.1, Fig. 6(c, d): 'a time delay of approximately 6 ms between v and v_r'; +-2 ms = one 2 ms RTDE sample either side"
  - key: servo.pd_frequency_hz   # the PD's natural frequency, not the -3 dB bandwidth
    range: [15.0, 40.0]     # Hz
    distribution: log-uniform
    source: "UR publishes no servo gains; the shipped 25 Hz is a guess; issue 9 found 15 Hz (neither bounces) to 40 Hz (both bounce) plausible"
  - key: world.pole_stiffness
    range: [3.0e4, 5.0e5]   # N/m, the first bending mode's stiffness at the contact
    distribution: log-uniform
    source: "world.pole_mode: 3EI/h^3 of the 25 mm aluminium rod, 3.2e4 N/m at h = 0.5 m to 5.0e5 N/m at h = 0.2 m; the paper does not state the contact height"
  - key: world.pole_mass
    range: [0.05, 0.2]      # kg, that mode's modal mass
    distribution: log-uniform
    source: "world.pole_mode: Rayleigh 33/140 of the rod's mass, 0.062 kg at h = 0.2 m to 0.156 kg at h = 0.5 m, widened for the clamp"
  - key: world.pole_damping
    range: [0.5, 20.0]      # N s/m, that mode's damping
    distribution: log-uniform
    source: "2 zeta sqrt(k m) with zeta 0.005-0.05 (clamped aluminium) over the k and m above: 0.7 to 18 N s/m"
  - key: sensor.current_noise
    range: [0.003, 0.03]    # A, std of getActualCurrent's white noise
    distribution: log-uniform
    source: "guess: the shipped 0.01 A x/3; 0.01 A x k_t 18 Nm/A = 0.18 Nm on joint 0, below Table 3's cP f_c std 0.75 Nm"
  - key: robot.frictionloss
    joint: 0
    range: [0.5, 5.0]       # Nm, Coulomb friction of joint 0 (shipped 2)
    distribution: uniform
    source: "model.py COULOMB_FRICTION (2 Nm, scaled from UR5 identifications by torque size) x/4 to x2.5; DESIGN.md: 'several Nm on the large joints'; issue 9 probed 2 and 5 Nm"
  - key: robot.damping
    joint: 0
    range: [0.5, 5.0]       # Nm s/rad, viscous friction of joint 0 (shipped 2)
    distribution: log-uniform
    source: "model.py VISCOUS_FRICTION (2 Nm s/rad) x/4 to x2.5; no UR3e identification at hand"
  - key: robot.armature
    scale: true
    range: [0.5, 2.0]       # x the model's reflected rotor inertia, every joint
    distribution: log-uniform
    source: "admitgym/sim/model.py ARMATURE: rotor inertia x (~100:1)^2, an estimate; x/2 for the unknown rotor inertia and gear ratio"
  - key: robot.gear_stiffness
    scale: true
    range: [0.5, 2.0]       # x model.py GEAR_STIFFNESS (2e4 Nm/rad on joints 0-1; wrists 2-3 rigid), every joint
    distribution: log-uniform
    source: "model.py: catalogue torsional stiffness of strain-wave gears of these sizes, x/2 to x2 for the load range and the catalogue's three-slope curve"
  - key: robot.gear_damping
    scale: true
    range: [0.3, 3.0]       # x model.py GEAR_DAMPING (5 Nm s/rad on joints 0-1), every joint
    distribution: log-uniform
    source: "model.py: a few percent of critical for the rotor-link mode; x/3 to x3"
  - key: world.hand.mass
    range: [1.0, 3.0]       # kg, hand and forearm at the flange
    distribution: uniform
    calibrate: false
    source: "world.py: human arm end-point mass of the order of 1-3 kg (Mussa-Ivaldi, Hogan and Bizzi 1985; Tsuji et al. 1995)"
  - key: world.hand.grasp_stiffness
    range: [500.0, 5000.0]  # N/m, the co-contracted arm holding the end effector (period B)
    distribution: log-uniform
    calibrate: false
    source: "world.py: hundreds of N/m relaxed to a few thousand with co-contraction (Mussa-Ivaldi et al. 1985; Dolan et al. 1993)"
  - key: world.hand.grasp_damping
    range: [10.0, 80.0]     # N s/m
    distribution: log-uniform
    calibrate: false
    source: "world.py: 10-50 N s/m (Dolan et al. 1993; Tsuji et al. 1995), widened for a firm grasp"
  - key: world.hand.palm_stiffness
    range: [5.0e3, 5.0e4]   # N/m, the palm's tissue between hand mass and flange
    distribution: log-uniform
    calibrate: false
    source: "guess (world.py): the shipped 2e4 N/m x/4 to x2.5"
  - key: world.hand.palm_damping
    range: [30.0, 300.0]    # N s/m
    distribution: log-uniform
    calibrate: false
    source: "guess (world.py): the shipped 100 N s/m x/3 to x3"
