# admitgym twin calibration from `admitgym calibrate` (fit: paper Fig. 6 and Table 3; predicted:
# Tables 2 and 4; errors are natural log ratios twin/paper). Use with --calibration.
schema_version: 1
kind: twin-calibration
servo:
  dead_time: 0.0045
  bandwidth_hz: 39.9401
overrides:
  servo.dead_time: 0.0045
  servo.pd_frequency_hz: 39.9401
  world.pole_stiffness: 294916.0
  world.pole_mass: 0.198004
  world.pole_damping: 2.74151
  sensor.current_noise: 0.00937222
  robot.frictionloss:
  - 3.77514
  - 2.0
  - 1.0
  - 0.4
  - 0.4
  - 0.4
  robot.damping:
  - 2.25006
  - 2.0
  - 1.0
  - 0.3
  - 0.3
  - 0.3
  robot.armature:
  - 0.327412
  - 0.327412
  - 0.12278
  - 0.0327412
  - 0.0327412
  - 0.0327412
  robot.gear_stiffness:
  - 23175.0
  - 23175.0
  - 11587.5
  - 3476.24
  - 0.0
  - 0.0
  robot.gear_damping:
  - 1.6084
  - 1.6084
  - 0.643359
  - 0.16084
  - 0.16084
  - 0.16084
fit:
  parameters:
    servo.dead_time:
      value: 0.0045
      key: servo.dead_time
      range:
      - 0.004
      - 0.008
      distribution: uniform
      multiple_of: physics.timestep
      source: 'paper 4.1, Fig. 6(c, d): ''a time delay of approximately 6 ms between v and v_r''; +-2 ms = one 2 ms RTDE sample
        either side'
    servo.pd_frequency_hz:
      value: 39.9401
      key: servo.pd_frequency_hz
      range:
      - 15.0
      - 40.0
      distribution: log-uniform
      source: UR publishes no servo gains; the shipped 25 Hz is a guess; issue 9 found 15 Hz (neither bounces) to 40 Hz (both
        bounce) plausible
    world.pole_stiffness:
      value: 294916.0
      key: world.pole_stiffness
      range:
      - 30000.0
      - 500000.0
      distribution: log-uniform
      source: 'world.pole_mode: 3EI/h^3 of the 25 mm aluminium rod, 3.2e4 N/m at h = 0.5 m to 5.0e5 N/m at h = 0.2 m; the
        paper does not state the contact height'
    world.pole_mass:
      value: 0.198004
      key: world.pole_mass
      range:
      - 0.05
      - 0.2
      distribution: log-uniform
      source: 'world.pole_mode: Rayleigh 33/140 of the rod''s mass, 0.062 kg at h = 0.2 m to 0.156 kg at h = 0.5 m, widened
        for the clamp'
    world.pole_damping:
      value: 2.74151
      key: world.pole_damping
      range:
      - 0.5
      - 20.0
      distribution: log-uniform
      source: '2 zeta sqrt(k m) with zeta 0.005-0.05 (clamped aluminium) over the k and m above: 0.7 to 18 N s/m'
    sensor.current_noise:
      value: 0.00937222
      key: sensor.current_noise
      range:
      - 0.003
      - 0.03
      distribution: log-uniform
      source: 'guess: the shipped 0.01 A x/3; 0.01 A x k_t 18 Nm/A = 0.18 Nm on joint 0, below Table 3''s cP f_c std 0.75
        Nm'
    robot.frictionloss[0]:
      value: 3.77514
      key: robot.frictionloss
      range:
      - 0.5
      - 5.0
      distribution: uniform
      joint: 0
      source: 'model.py COULOMB_FRICTION (2 Nm, scaled from UR5 identifications by torque size) x/4 to x2.5; DESIGN.md: ''several
        Nm on the large joints''; issue 9 probed 2 and 5 Nm'
    robot.damping[0]:
      value: 2.25006
      key: robot.damping
      range:
      - 0.5
      - 5.0
      distribution: log-uniform
      joint: 0
      source: model.py VISCOUS_FRICTION (2 Nm s/rad) x/4 to x2.5; no UR3e identification at hand
    robot.armature*:
      value: 0.818531
      key: robot.armature
      range:
      - 0.5
      - 2.0
      distribution: log-uniform
      scale: true
      source: 'admitgym/sim/model.py ARMATURE: rotor inertia x (~100:1)^2, an estimate; x/2 for the unknown rotor inertia
        and gear ratio'
    robot.gear_stiffness*:
      value: 1.15875
      key: robot.gear_stiffness
      range:
      - 0.5
      - 2.0
      distribution: log-uniform
      scale: true
      source: 'model.py: catalogue torsional stiffness of strain-wave gears of these sizes, x/2 to x2 for the load range and
        the catalogue''s three-slope curve'
    robot.gear_damping*:
      value: 0.321679
      key: robot.gear_damping
      range:
      - 0.3
      - 3.0
      distribution: log-uniform
      scale: true
      source: 'model.py: a few percent of critical for the rotor-link mode; x/3 to x3'
  fixed: {}
  run_settings: {}
  objective: mean over the fitted signals of log(twin / paper)^2, twin = mean over the noise seeds
  objective_value: 0.0547892
  fit_rms_log_ratio: 0.234071
  prediction_rms_log_ratio: 0.693793
  fit_error:
    fig6.dead_time: -0.405465
    fig6.ramp_slope: -1.44329e-15
    table3.cN.q: 0.0924461
    table3.cN.v: 0.281086
    table3.cN.a: 0.0648979
    table3.cN.j: -0.128685
    table3.cN.f_c: 0.0978318
    table3.cP.q: -0.176133
    table3.cP.v: 0.376835
    table3.cP.a: 0.372137
    table3.cP.j: -0.158573
    table3.cP.f_c: -0.196244
  prediction_error:
    table2.cN.q: -0.596883
    table2.cN.v: -0.402362
    table2.cN.a: -0.345148
    table2.cN.j: -0.254279
    table2.cN.f_c: -0.538675
    table2.cP.q: -0.977283
    table2.cP.v: 0.827174
    table2.cP.a: 0.956618
    table2.cP.j: -0.0416564
    table2.cP.f_c: 0.746877
    table4.cN.f_c_hp0: -0.996687
    table4.cN.f_c_hp1: -0.705762
    table4.cN.f_c_hp2: -0.309881
    table4.cN.f_c_hp3: -0.0395966
    table4.cN.f_c_hp4: -0.428133
    table4.cN.f_c_hp5: -0.246905
    table4.cP.f_c_hp0: -1.08714
    table4.cP.f_c_hp1: -1.34804
    table4.cP.f_c_hp2: -1.03557
    table4.cP.f_c_hp3: -0.627523
    table4.cP.f_c_hp4: -0.425729
    table4.cP.f_c_hp5: -0.061056
  twin:
    fig6.dead_time: 0.004
    fig6.ramp_slope: 10.0
    table3.cN.q: 0.000180981
    table3.cN.v: 0.00646389
    table3.cN.a: 0.64023
    table3.cN.j: 136.284
    table3.cN.f_c: 2.15042
    table3.cP.q: 0.000100621
    table3.cP.v: 0.00241972
    table3.cP.a: 0.275658
    table3.cP.j: 81.9226
    table3.cP.f_c: 0.616359
    table2.cN.q: 0.00139283
    table2.cN.v: 0.0145116
    table2.cN.a: 1.64283
    table2.cN.j: 231.867
    table2.cN.f_c: 4.20719
    table2.cP.q: 0.000260046
    table2.cP.v: 0.00411633
    table2.cP.a: 0.494547
    table2.cP.j: 95.9199
    table2.cP.f_c: 1.70942
    table4.cN.f_c_hp0: 0.915369
    table4.cN.f_c_hp1: 1.13558
    table4.cN.f_c_hp2: 0.630839
    table4.cN.f_c_hp3: 0.1634
    table4.cN.f_c_hp4: 0.0716897
    table4.cN.f_c_hp5: 0.0468729
    table4.cP.f_c_hp0: 0.236026
    table4.cP.f_c_hp1: 0.241567
    table4.cP.f_c_hp2: 0.124258
    table4.cP.f_c_hp3: 0.042713
    table4.cP.f_c_hp4: 0.0391976
    table4.cP.f_c_hp5: 0.0376308
  paper:
    fig6.dead_time: 0.006
    fig6.ramp_slope: 10.0
    table3.cN.q: 0.000165
    table3.cN.v: 0.00488
    table3.cN.a: 0.6
    table3.cN.j: 155.0
    table3.cN.f_c: 1.95
    table3.cP.q: 0.00012
    table3.cP.v: 0.00166
    table3.cP.a: 0.19
    table3.cP.j: 96.0
    table3.cP.f_c: 0.75
    table2.cN.q: 0.00253
    table2.cN.v: 0.0217
    table2.cN.a: 2.32
    table2.cN.j: 299.0
    table2.cN.f_c: 7.21
    table2.cP.q: 0.000691
    table2.cP.v: 0.0018
    table2.cP.a: 0.19
    table2.cP.j: 100.0
    table2.cP.f_c: 0.81
    table4.cN.f_c_hp0: 2.48
    table4.cN.f_c_hp1: 2.3
    table4.cN.f_c_hp2: 0.86
    table4.cN.f_c_hp3: 0.17
    table4.cN.f_c_hp4: 0.11
    table4.cN.f_c_hp5: 0.06
    table4.cP.f_c_hp0: 0.7
    table4.cP.f_c_hp1: 0.93
    table4.cP.f_c_hp2: 0.35
    table4.cP.f_c_hp3: 0.08
    table4.cP.f_c_hp4: 0.06
    table4.cP.f_c_hp5: 0.04
  noise_seeds:
  - 0
  - 1
  - 2
  search_seed: 0
  budget: 240
  evaluations: 240
  optimizer: scipy differential_evolution, population 40, 5 generations, no polish
provenance:
  code_version: 0.1.0+g52f8e351e00c
  command: admitgym calibrate --budget 240 --seeds 0,1,2 --seed 0 --workers 2
  date: '2026-12-15T00:40:10Z'
  ensemble_config: configs/twin/ensemble.yaml
  identify_calibration: null
  elapsed_s: 153.1
