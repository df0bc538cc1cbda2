# admitgym limiter profile: eq. (28) parameters per controlled joint, for `admitgym run`.
# Units are listed under `units`. Validate with `admitgym evaluate --profile THIS_FILE`.
schema_version: 1
robot: ur3e
description: 'NOT TUNED (not better than Table 1 on its use) admitgym: best parameters of /tmp/circ3/runs/circle
  (cmaes). Declared use: circle.'
variant: cP
T: 0.002
joints: [0, 1, 2, 3, 4, 5]
limiter:
  M: [0.0625, 0.0625, 0.0625, 0.0625, 0.0625, 0.0625]
  B: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
  K: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  V: [1.5, 1.5, 1.5, 1.5, 1.5, 1.5]
  A: [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]
  J: [112.05852080233115, 126.69049944375269, 193.96495883852612, 279.6911142352742, 1125.9461701342946,
    475.6510465845362]
  P: [0.04266216265505336, 0.037503724754223505, 0.023801629841030264, 0.01589274082394276, 0.015, 0.015]
  H: [8887.138519866983, 1153.763490293001, 1005.2906563780223, 959.9119747055635, 5649.031510927163,
    13259.787598370804]
  Js: [387.92440881655267, 182.680696718715, 197.86188216451322, 311.9859823859661, 1423.686352464861,
    1042.1902058354558]
  Jy: [9.9969678127857, 10.750115775641424, 14.01960393278907, 32.4089164695217, 54.8331739834232, 44.16558406535638]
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
  code_version: 0.1.0+ge22ae8ad0a00.dirty
  method: cmaes
  run: /tmp/circ3/runs/circle
  config:
    algo: ppo
    seed: 0
    episodes: 3200
    n_envs: 2
    vector: subproc
    checkpoint_every: 200
    env:
      config: null
      context_set: train
      scenarios: [circle]
      weights: {vibration: 1.0, responsiveness: 0.0, contact_loss: 1.0, violation: 10.0, joint_vibration_hinge: 10.0}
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
  config_hash: 2f8b12ba999d66d492fad0ecc73beec1dec354b46644e4de877ea4edb8179053
  scenario_set:
    scenarios: [circle]
    context_set: train
  seed: 0
  date: '2026-12-15T10:06:46+00:00'
  context: null
  calibration: null
  front_point: null
  declared_use: circle
  tuned: false
evaluation:
  settings:
    contexts: heldout
    seeds: 5
    episodes: null
    scenarios: [circle]
    calibration: null
    overrides: {}
    code_version: 0.1.0+ge22ae8ad0a00.dirty
    params:
      M: [0.0625, 0.0625, 0.0625, 0.0625, 0.0625, 0.0625]
      B: [0.5, 0.5, 0.5, 0.5, 0.5, 0.5]
      K: 0.0
      V: [1.5, 1.5, 1.5, 1.5, 1.5, 1.5]
      A: [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]
      J: [112.05852080233115, 126.69049944375269, 193.96495883852612, 279.6911142352742, 1125.9461701342946,
        475.6510465845362]
      P: [0.04266216265505336, 0.037503724754223505, 0.023801629841030264, 0.01589274082394276, 0.015,
        0.015]
      H: [8887.138519866983, 1153.763490293001, 1005.2906563780223, 959.9119747055635, 5649.031510927163,
        13259.787598370804]
      Js: [387.92440881655267, 182.680696718715, 197.86188216451322, 311.9859823859661, 1423.686352464861,
        1042.1902058354558]
      Jy: [9.9969678127857, 10.750115775641424, 14.01960393278907, 32.4089164695217, 54.8331739834232,
        44.16558406535638]
      T: 0.002
    wall_s: 99.69
    schedule: null
  declared_use: circle
  verdict:
    tuned: false
    line: 'NOT TUNED: this profile is not better than Table 1 on its declared use (circle) on held-out
      contexts (circle: joint 0 lag_error ratio CI high <= 1.10 (non-inferiority) fails (1.124 [1.073,
      1.180]); circle: joint 2 lag_error ratio CI high <= 1.10 (non-inferiority) fails (1.146 [1.111,
      1.181])); deploy Table 1 (configs/profiles/paper-table1.yaml) instead.'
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
      value: 0.4911761675056035
      ci: [0.47651035770139605, 0.5063056942696571]
      ok: true
    - scenario: circle
      check: lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 1.0059585595922211
      ci: [0.9785362163284115, 1.0324242259856586]
      ok: true
    - {scenario: circle, check: extra contact losses <= 0, value: 0.0, ok: true}
    - {scenario: circle, check: extra violations <= 0, value: 0.0, ok: true}
    - scenario: circle
      check: joint 0 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 1.1243435409152922
      ci: [1.0728244080400333, 1.1804383536213203]
      ok: false
    - scenario: circle
      check: joint 1 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 1.0561625553525822
      ci: [1.0224109519708853, 1.089856473763305]
      ok: true
    - scenario: circle
      check: joint 2 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 1.1457545753774188
      ci: [1.110702162728106, 1.1807171667999514]
      ok: false
    - scenario: circle
      check: joint 3 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.760756098016931
      ci: [0.7373860168822894, 0.7827588064717935]
      ok: true
    - scenario: circle
      check: joint 4 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.4564559871620844
      ci: [0.4420144566237991, 0.47240859756688786]
      ok: true
    - scenario: circle
      check: joint 5 lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.921714858804409
      ci: [0.9072309639105371, 0.9361119417965804]
      ok: true
    - scenario: circle
      check: joint 0 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.4166683186609436
      ci: [0.4021395785965972, 0.43154798856792176]
      ok: true
    - scenario: circle
      check: joint 1 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.5042302426992178
      ci: [0.4880097106329712, 0.5206688108210629]
      ok: true
    - scenario: circle
      check: joint 2 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.5249169688620977
      ci: [0.5063599309085799, 0.5430048473914152]
      ok: true
    - scenario: circle
      check: joint 3 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.5986229868343907
      ci: [0.5801001274756931, 0.6181922106977215]
      ok: true
    - scenario: circle
      check: joint 4 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.7029321191970299
      ci: [0.6655877799469051, 0.7436979148671404]
      ok: true
    - scenario: circle
      check: joint 5 vibration ratio CI high <= 1.10 (non-inferiority)
      value: 0.9189042472055085
      ci: [0.8836984583225478, 0.95338637770339]
      ok: true
  summary:
    circle:
      profile:
        vibration: 0.04023456862325461
        vibration_measured: 0.1325697672058648
        noise_floor: 0.11936164390565555
        response: 0.17367483759545052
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
          vibration: {ratio: 0.4911761675056035, ci_low: 0.47651035770139605, ci_high: 0.5063056942696571}
          response: {ratio: 1.0059585595922211, ci_low: 0.9785362163284115, ci_high: 1.0324242259856586}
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
