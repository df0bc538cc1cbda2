# admitgym limiter profile: eq. (28) parameters per controlled joint, for `admitgym run`.
# Units are listed under `units`. Validate with `admitgym evaluate --profile THIS_FILE`.
schema_version: 1
robot: ur3e
description: 'Tuned by admitgym: best parameters of /tmp/circ4/runs/circle (cmaes). Declared use: circle.'
variant: cP
T: 0.002
joints: [0, 1, 2, 3, 4, 5]
limiter:
  M: [0.0625, 0.0625, 0.0625, 0.0625, 0.0625, 0.0625]
  B: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
  K: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  V: [1.5, 1.5, 1.5, 1.5, 1.5, 1.5]
  A: [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]
  J: [126.56091225649524, 100.24782610032928, 357.0102855031439, 731.6510352887998, 333.64318880993295,
    309.44094302742656]
  P: [0.03754417512440644, 0.047924269672829936, 0.015, 0.015, 0.015, 0.015]
  H: [3614.741830231553, 915.8894219344099, 1334.9138610442592, 2373.5412305508203, 1265.6221556514874,
    2859.531772544304]
  Js: [132.12787782484997, 152.12299329315158, 576.2228552860021, 1175.0980556199345, 535.2597145803833,
    794.3740895643183]
  Jy: [14.323099413893102, 9.05614686319283, 6.556549204079849, 19.027793003807663, 47.96579865211474,
    42.11766201552268]
dead_zone: [4.0, 6.0, 3.0, 1.0, 0.5, 0.4]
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
  code_version: 0.1.0+ge16a0837f471
  method: cmaes
  run: /tmp/circ4/runs/circle
  config:
    algo: ppo
    seed: 0
    episodes: 3200
    n_envs: 2
    vector: native
    checkpoint_every: 200
    env:
      config: null
      context_set: train
      scenarios: [circle]
      weights: {vibration: 1.0, responsiveness: 0.0, contact_loss: 1.0, violation: 10.0, joint_vibration_hinge: 10.0,
        response_margin: 0.0}
      episode_overrides:
        circle: {duration: 13.0}
      calibration: null
      action_space: null
      per_joint: true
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
    random: {repeats: 1, center: null, radius: 0.2, common: false}
    cmaes: {sigma0: 0.3, popsize: 16, repeats: 3, x0: table1, maxstd: 0.5, restarts: 2}
    optuna: {sampler: nsga2, population: 16, contexts: 8, batch: 4, storage: null, study_name: null, schedule: none,
      response_bound: 1.1}
    selection: {top: 4, contexts: 8}
  config_hash: 2e8448e1e94b4f05bf6c4f4377150411578b8f486303abb84b19046688f1ce53
  scenario_set:
    scenarios: [circle]
    context_set: train
  seed: 0
  date: '2026-12-15T10:40:24+00:00'
  context: null
  calibration: null
  front_point: null
  declared_use: circle
  tuned: true
evaluation:
  settings:
    contexts: heldout
    seeds: 5
    episodes: null
    scenarios: [circle]
    calibration: null
    overrides: {}
    code_version: 0.1.0+ge16a0837f471
    params:
      M: [0.0625, 0.0625, 0.0625, 0.0625, 0.0625, 0.0625]
      B: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
      K: 0.0
      V: [1.5, 1.5, 1.5, 1.5, 1.5, 1.5]
      A: [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]
      J: [126.56091225649524, 100.24782610032928, 357.0102855031439, 731.6510352887998, 333.64318880993295,
        309.44094302742656]
      P: [0.03754417512440644, 0.047924269672829936, 0.015, 0.015, 0.015, 0.015]
      H: [3614.741830231553, 915.8894219344099, 1334.9138610442592, 2373.5412305508203, 1265.6221556514874,
        2859.531772544304]
      Js: [132.12787782484997, 152.12299329315158, 576.2228552860021, 1175.0980556199345, 535.2597145803833,
        794.3740895643183]
      Jy: [14.323099413893102, 9.05614686319283, 6.556549204079849, 19.027793003807663, 47.96579865211474,
        42.11766201552268]
      T: 0.002
    wall_s: 89.21
    schedule: null
  declared_use: circle
  verdict:
    tuned: true
    line: 'TUNED: this profile is better than Table 1 on its declared use (circle) on held-out contexts.'
    checks:
    - {scenario: circle, check: the whole held-out grid, value: true, ok: true, why: not the whole held-out
        grid (the evaluation ran a draw of its contexts; run it without --episodes)}
    - {scenario: circle, check: evaluated on held-out contexts, value: heldout, ok: true, why: 'not evaluated
        on held-out contexts (context set: heldout)'}
    - scenario: circle
      check: enough evidence (>= 20 contexts x >= 3 replicates)
      value: [32, 4]
      ok: true
      why: 'not enough evidence: 32 contexts x 4 replicates, the rule needs >= 20 x >= 3'
    - scenario: circle
      check: vibration ratio CI high < 1
      value: 0.5183193470254376
      ci: [0.5046600489741759, 0.5321749436488323]
      ok: true
    - scenario: circle
      check: lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.8955356090057578
      ci: [0.8704888120339087, 0.9208842313448492]
      ok: true
    - {scenario: circle, check: extra contact losses <= 0, value: 0.0, ok: true}
    - {scenario: circle, check: extra violations <= 0, value: 0.0, ok: true}
    - scenario: circle
      check: joint 0 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.965018354559016
      ci: [0.9357752281590681, 0.9966655571572668]
      ok: true
    - scenario: circle
      check: joint 1 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.9836128341210222
      ci: [0.9483373429105273, 1.0209304887632198]
      ok: true
    - scenario: circle
      check: joint 2 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.9422640736776139
      ci: [0.9017565313491298, 0.9815477245206549]
      ok: true
    - scenario: circle
      check: joint 3 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.793450258572872
      ci: [0.7601944082619222, 0.8264661771778896]
      ok: true
    - scenario: circle
      check: joint 4 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.4687511856535934
      ci: [0.4590618101596936, 0.4791831790243064]
      ok: true
    - scenario: circle
      check: joint 5 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.7365637650625098
      ci: [0.7270004462822782, 0.7464556301601111]
      ok: true
    - scenario: circle
      check: joint 0 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.5341558381333185
      ci: [0.5190942488872825, 0.549835207391477]
      ok: true
    - scenario: circle
      check: joint 1 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.4680595351837726
      ci: [0.4552068619896951, 0.4810195106309491]
      ok: true
    - scenario: circle
      check: joint 2 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.5072046287970804
      ci: [0.48558432792448486, 0.530191290607588]
      ok: true
    - scenario: circle
      check: joint 3 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.566348823278623
      ci: [0.5440652823207704, 0.5919314418845434]
      ok: true
    - scenario: circle
      check: joint 4 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.7620358069523901
      ci: [0.7316051934780331, 0.79454586938712]
      ok: true
    - scenario: circle
      check: joint 5 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.962249313015562
      ci: [0.9309564097385834, 0.9931036868367566]
      ok: true
  summary:
    circle:
      profile:
        vibration: 0.04237887802328675
        vibration_measured: 0.13361281832020122
        noise_floor: 0.11936164390565555
        response: 0.1555258007446232
        response_kind: lag_error
        impact_ratio: 1.0
        force_iae_s: 0.0
        settling_s: 0.0
        contact_losses: 0
        violations: 0
        episodes: 153
        contexts: 32
        left_out:
          episodes: 7
          contexts: 0
          twins: [6]
          rule: paper or cN at the torque cap on more than 5% of the ticks
          capped: {profile: 7, paper: 7, cN: 7}
          capped_kept: {profile: 0, paper: 0, cN: 0}
        vs_table1:
          vibration: {ratio: 0.5183193470254376, ci_low: 0.5046600489741759, ci_high: 0.5321749436488323}
          response: {ratio: 0.8955356090057578, ci_low: 0.8704888120339087, ci_high: 0.9208842313448492}
          contact_losses: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
          violations: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
      paper:
        vibration: 0.08251362124875024
        vibration_measured: 0.1582623673205452
        noise_floor: 0.11936164390565555
        response: 0.17087106010735623
        response_kind: lag_error
        impact_ratio: 1.0
        force_iae_s: 0.0
        settling_s: 0.0
        contact_losses: 0
        violations: 0
        episodes: 153
        contexts: 32
        left_out:
          episodes: 7
          contexts: 0
          twins: [6]
          rule: paper or cN at the torque cap on more than 5% of the ticks
          capped: {profile: 7, paper: 7, cN: 7}
          capped_kept: {profile: 0, paper: 0, cN: 0}
      cN:
        vibration: 0.4989130331325565
        vibration_measured: 0.5250492273491233
        noise_floor: 0.11936164390565555
        response: 0.17620485289767712
        response_kind: lag_error
        impact_ratio: 1.0
        force_iae_s: 0.0
        settling_s: 0.0
        contact_losses: 0
        violations: 0
        episodes: 153
        contexts: 32
        left_out:
          episodes: 7
          contexts: 0
          twins: [6]
          rule: paper or cN at the torque cap on more than 5% of the ticks
          capped: {profile: 7, paper: 7, cN: 7}
          capped_kept: {profile: 0, paper: 0, cN: 0}
        vs_table1:
          vibration: {ratio: 5.975298228833214, ci_low: 5.76628736021509, ci_high: 6.18965570127483}
          response: {ratio: 0.9670120144450068, ci_low: 0.8959455052980512, ci_high: 1.046827747606535}
          contact_losses: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
          violations: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
