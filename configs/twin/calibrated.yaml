# admitgym twin calibration from `admitgym calibrate` (fit: paper Fig. 6 and Table 3; predicted:
# Tables 2 and 4; errors are natural log ratios twin/paper). Use with --calibration.
schema_version: 1
kind: twin-calibration
servo:
  dead_time: 0.0045
  bandwidth_hz: 37.0597
overrides:
  servo.dead_time: 0.0045
  servo.pd_frequency_hz: 37.0597
  world.pole_stiffness: 305617.0
  world.pole_mass: 0.129181
  world.pole_damping: 1.20525
  sensor.current_noise: 0.0238958
  robot.frictionloss:
  - 1.74289
  - 2.0
  - 1.0
  - 0.4
  - 0.4
  - 0.4
  robot.damping:
  - 1.38867
  - 2.0
  - 1.0
  - 0.3
  - 0.3
  - 0.3
  robot.armature:
  - 0.384253
  - 0.384253
  - 0.144095
  - 0.0384253
  - 0.0384253
  - 0.0384253
  robot.gear_stiffness:
  - 24771.7
  - 24771.7
  - 12385.9
  - 3715.76
  - 3715.76
  - 3715.76
  robot.gear_damping:
  - 6.14074
  - 6.14074
  - 2.4563
  - 0.614074
  - 0.614074
  - 0.614074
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
      value: 37.0597
      key: servo.pd_frequency_hz
      range:
      - 15.0
      - 40.0
      distribution: log-uniform
      source: UR publishes no servo gains; the shipped 25 Hz is a guess; issue 9 found 15 Hz (neither bounces) to 40 Hz (both
        bounce) plausible
    world.pole_stiffness:
      value: 305617.0
      key: world.pole_stiffness
      range:
      - 30000.0
      - 500000.0
      distribution: log-uniform
      source: 'world.pole_mode: 3EI/h^3 of the 25 mm aluminium rod, 3.2e4 N/m at h = 0.5 m to 5.0e5 N/m at h = 0.2 m; the
        paper does not state the contact height'
    world.pole_mass:
      value: 0.129181
      key: world.pole_mass
      range:
      - 0.05
      - 0.2
      distribution: log-uniform
      source: 'world.pole_mode: Rayleigh 33/140 of the rod''s mass, 0.062 kg at h = 0.2 m to 0.156 kg at h = 0.5 m, widened
        for the clamp'
    world.pole_damping:
      value: 1.20525
      key: world.pole_damping
      range:
      - 0.5
      - 20.0
      distribution: log-uniform
      source: '2 zeta sqrt(k m) with zeta 0.005-0.05 (clamped aluminium) over the k and m above: 0.7 to 18 N s/m'
    sensor.current_noise:
      value: 0.0238958
      key: sensor.current_noise
      range:
      - 0.003
      - 0.03
      distribution: log-uniform
      source: 'guess: the shipped 0.01 A x/3; 0.01 A x k_t 18 Nm/A = 0.18 Nm on joint 0, below Table 3''s cP f_c std 0.75
        Nm'
    robot.frictionloss[0]:
      value: 1.74289
      key: robot.frictionloss
      range:
      - 0.5
      - 5.0
      distribution: uniform
      joint: 0
      source: 'model.py COULOMB_FRICTION (2 Nm, scaled from UR5 identifications by torque size) x/4 to x2.5; DESIGN.md: ''several
        Nm on the large joints''; issue 9 probed 2 and 5 Nm'
    robot.damping[0]:
      value: 1.38867
      key: robot.damping
      range:
      - 0.5
      - 5.0
      distribution: log-uniform
      joint: 0
      source: model.py VISCOUS_FRICTION (2 Nm s/rad) x/4 to x2.5; no UR3e identification at hand
    robot.armature*:
      value: 0.960633
      key: robot.armature
      range:
      - 0.5
      - 2.0
      distribution: log-uniform
      scale: true
      source: 'admitgym/sim/model.py ARMATURE: rotor inertia x (~100:1)^2, an estimate; x/2 for the unknown rotor inertia
        and gear ratio'
    robot.gear_stiffness*:
      value: 1.23859
      key: robot.gear_stiffness
      range:
      - 0.5
      - 1.25
      distribution: log-uniform
      scale: true
      source: 'model.py: catalogue torsional stiffness of strain-wave gears of these sizes, x/2 for the load range; capped
        at x1.25: above x1.4 with gear damping x0.3 the twin''s 0.5 ms integration diverges'
    robot.gear_damping*:
      value: 1.22815
      key: robot.gear_damping
      range:
      - 0.5
      - 3.0
      distribution: log-uniform
      scale: true
      source: 'model.py: a few percent of critical for the rotor-link mode; x/2 to x3 (below x0.5 the twin''s 0.5 ms integration
        diverges with the stiffer gears)'
  fixed: {}
  run_settings: {}
  objective: mean over the fitted signals of log(twin / paper)^2, twin = mean over the noise seeds
  objective_value: 0.0582278
  fit_rms_log_ratio: 0.241304
  prediction_rms_log_ratio: 0.657447
  fit_error:
    fig6.dead_time: -0.405465
    fig6.ramp_slope: -1.44329e-15
    table3.cN.q: 0.316249
    table3.cN.v: 0.386515
    table3.cN.a: -0.000263442
    table3.cN.j: -0.025383
    table3.cN.f_c: -0.13174
    table3.cP.q: 0.149386
    table3.cP.v: 0.435209
    table3.cP.a: 0.225977
    table3.cP.j: -0.0396622
    table3.cP.f_c: 0.0506317
  prediction_error:
    table2.cN.q: -1.71313
    table2.cN.v: -0.626724
    table2.cN.a: -0.461615
    table2.cN.j: -0.205069
    table2.cN.f_c: -1.06018
    table2.cP.q: -0.0474856
    table2.cP.v: 0.646047
    table2.cP.a: 0.792034
    table2.cP.j: 0.000488211
    table2.cP.f_c: 0.465042
    table4.cN.f_c_hp0: -0.916438
    table4.cN.f_c_hp1: -0.680943
    table4.cN.f_c_hp2: -0.32208
    table4.cN.f_c_hp3: 0.00329976
    table4.cN.f_c_hp4: -0.00950617
    table4.cN.f_c_hp5: 0.514276
    table4.cP.f_c_hp0: -0.448141
    table4.cP.f_c_hp1: -0.739931
    table4.cP.f_c_hp2: -0.413781
    table4.cP.f_c_hp3: 0.168845
    table4.cP.f_c_hp4: 0.440185
    table4.cP.f_c_hp5: 0.851823
  twin:
    fig6.dead_time: 0.004
    fig6.ramp_slope: 10.0
    table3.cN.q: 0.000226375
    table3.cN.v: 0.00718259
    table3.cN.a: 0.599842
    table3.cN.j: 151.115
    table3.cN.f_c: 1.70931
    table3.cP.q: 0.000139335
    table3.cP.v: 0.00256517
    table3.cP.a: 0.238174
    table3.cP.j: 92.267
    table3.cP.f_c: 0.788952
    table2.cN.q: 0.000456161
    table2.cN.v: 0.0115952
    table2.cN.a: 1.46221
    table2.cN.j: 243.563
    table2.cN.f_c: 2.49751
    table2.cP.q: 0.000658954
    table2.cP.v: 0.00343437
    table2.cP.a: 0.419498
    table2.cP.j: 100.049
    table2.cP.f_c: 1.28959
    table4.cN.f_c_hp0: 0.991854
    table4.cN.f_c_hp1: 1.16412
    table4.cN.f_c_hp2: 0.62319
    table4.cN.f_c_hp3: 0.170562
    table4.cN.f_c_hp4: 0.108959
    table4.cN.f_c_hp5: 0.100346
    table4.cP.f_c_hp0: 0.44717
    table4.cP.f_c_hp1: 0.443746
    table4.cP.f_c_hp2: 0.231401
    table4.cP.f_c_hp3: 0.0947149
    table4.cP.f_c_hp4: 0.0931797
    table4.cP.f_c_hp5: 0.0937567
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
  code_version: 0.1.0+ge355def07101.dirty
  command: admitgym calibrate --budget 240 --seeds 0,1,2 --seed 0 --workers 2
  date: '2026-12-15T00:21:27Z'
  ensemble_config: /work/wt-studies/configs/twin/ensemble.yaml
  identify_calibration: null
  elapsed_s: 229.0
