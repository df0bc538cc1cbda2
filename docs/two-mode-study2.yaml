# admitgym limiter profile: eq. (28) parameters per controlled joint, for `admitgym run`.
# Units are listed under `units`. Validate with `admitgym evaluate --profile THIS_FILE`.
schema_version: 2
robot: ur3e
description: 'NOT TUNED (not better than Table 1 on its use) admitgym: best parameters of runs/two-mode
  (optuna), a 2-set schedule. Declared use: mixed.'
variant: cP
T: 0.002
joints: [0]
schedule:
  dwell: 248
  threshold_on:
  - [1.744276483956841]
  threshold_off:
  - [0.8850475508678076]
  sets:
  - name: free_motion
    limiter:
      M: [0.0625]
      B: [0.5]
      K: [1.0]
      V: [1.5]
      A: [5.0]
      J: [149.8476298863298]
      P: [0.035203967509896066]
      H: [1533.1298064849511]
      Js: [188.28628296265018]
      Jy: [1.5182642472868009]
  - name: contact
    limiter:
      M: [0.0625]
      B: [0.5]
      K: [1.0]
      V: [1.5]
      A: [5.0]
      J: [134.521431237308]
      P: [0.035203967509896066]
      H: [3881.6713438954093]
      Js: [28670.614502609817]
      Jy: [4.701905628031344]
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
provenance:
  code_version: 0.1.0+g9b5676f25ec4
  method: optuna
  run: runs/two-mode
  config:
    algo: ppo
    seed: 0
    episodes: 2800
    n_envs: 2
    checkpoint_every: 200
    env:
      config: null
      context_set: train
      scenarios: [contact, hand]
      weights: null
      episode_overrides:
        contact: {duration: 4.0}
        hand: {duration: 5.0}
      calibration: null
      action_space: null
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
    cmaes: {sigma0: 0.3, popsize: 8, repeats: 4, x0: table1, maxstd: 0.5}
    optuna: {sampler: tpe, population: 16, contexts: 16, batch: 4, storage: null, study_name: null, schedule: two_mode,
      response_bound: 1.0}
    selection: {top: 4, contexts: 8}
  config_hash: e8f01177575a968b126cec0b91c153fe812abd0188fd0fc64582b96f528b81c3
  scenario_set:
    scenarios: [contact, hand]
    context_set: train
  seed: 0
  context: null
  calibration: null
  front_point: null
  date: '2026-12-15T06:53:26+00:00'
  declared_use: mixed
  tuned: false
evaluation:
  settings:
    contexts: heldout
    seeds: 5
    episodes: null
    scenarios: [contact, hand]
    calibration: null
    overrides: {}
    code_version: 0.1.0+g9b5676f25ec4
    params: {M: 0.0625, B: 0.5, K: 1.0, V: 1.5, A: 5.0, J: 149.8476298863298, P: 0.035203967509896066,
      H: 1533.1298064849511, Js: 188.28628296265018, Jy: 1.5182642472868009, T: 0.002}
    wall_s: 213.58
    schedule:
      sets:
      - {M: 0.0625, B: 0.5, K: 1.0, V: 1.5, A: 5.0, J: 149.8476298863298, P: 0.035203967509896066, H: 1533.1298064849511,
        Js: 188.28628296265018, Jy: 1.5182642472868009, T: 0.002}
      - {M: 0.0625, B: 0.5, K: 1.0, V: 1.5, A: 5.0, J: 134.521431237308, P: 0.035203967509896066, H: 3881.6713438954093,
        Js: 28670.614502609817, Jy: 4.701905628031344, T: 0.002}
      threshold_on: [1.744276483956841]
      threshold_off: [0.8850475508678076]
      dwell: 248
  declared_use: mixed
  verdict:
    tuned: false
    line: 'NOT TUNED: this profile is not better than Table 1 on its declared use (mixed) on held-out
      contexts (contact: extra contact losses <= 0 fails (+81)); deploy Table 1 (configs/profiles/paper-table1.yaml)
      instead.'
    checks:
    - {scenario: contact, check: the whole held-out grid, value: true, ok: true, why: not the whole held-out
        grid (the evaluation ran a draw of its contexts; run it without --episodes)}
    - {scenario: contact, check: evaluated on held-out contexts, value: heldout, ok: true, why: 'not evaluated
        on held-out contexts (context set: heldout)'}
    - scenario: contact
      check: enough evidence (>= 20 contexts x >= 3 replicates)
      value: [128, 5]
      ok: true
      why: 'not enough evidence: 128 contexts x 5 replicates, the rule needs >= 20 x >= 3'
    - scenario: contact
      check: vibration ratio CI high < 1
      value: 0.35899187930601356
      ci: [0.34993094914468253, 0.3684684534834788]
      ok: true
    - scenario: contact
      check: force_iae_s ratio CI high <= 1.10 (non-inferiority)
      value: 0.790203164504456
      ci: [0.7360071898602292, 0.8505505215616475]
      ok: true
    - scenario: contact
      check: impact_ratio ratio CI high <= 1.10 (non-inferiority)
      value: 1.045668481463461
      ci: [1.0170286706604335, 1.0823721977863787]
      ok: true
    - {scenario: contact, check: extra contact losses <= 0, value: 81.0, ok: false}
    - {scenario: contact, check: extra violations <= 0, value: 0.0, ok: true}
    - {scenario: hand, check: the whole held-out grid, value: true, ok: true, why: not the whole held-out
        grid (the evaluation ran a draw of its contexts; run it without --episodes)}
    - {scenario: hand, check: evaluated on held-out contexts, value: heldout, ok: true, why: 'not evaluated
        on held-out contexts (context set: heldout)'}
    - scenario: hand
      check: enough evidence (>= 20 contexts x >= 3 replicates)
      value: [32, 5]
      ok: true
      why: 'not enough evidence: 32 contexts x 5 replicates, the rule needs >= 20 x >= 3'
    - scenario: hand
      check: vibration ratio CI high < 1
      value: 0.8045234979192952
      ci: [0.7649871802356429, 0.8433414167976132]
      ok: true
    - scenario: hand
      check: lag_error ratio CI high <= 1.10 (non-inferiority)
      value: 0.9545821560305504
      ci: [0.905650074113986, 1.0062300634810804]
      ok: true
    - {scenario: hand, check: extra contact losses <= 0, value: 0.0, ok: true}
    - {scenario: hand, check: extra violations <= 0, value: 0.0, ok: true}
  summary:
    contact:
      profile:
        vibration: 0.13096707625334586
        vibration_measured: 0.2752737119758069
        noise_floor: 0.2129884938529499
        response: 0.3416493901347167
        response_kind: force_iae_s
        impact_ratio: 1.5583602077316587
        force_iae_s: 0.3416493901347167
        settling_s: 0.23289999999999988
        contact_losses: 81
        violations: 0
        episodes: 640
        contexts: 128
        vs_table1:
          vibration: {ratio: 0.35899187930601356, ci_low: 0.34993094914468253, ci_high: 0.3684684534834788}
          response: {ratio: 0.790203164504456, ci_low: 0.7360071898602292, ci_high: 0.8505505215616475}
          contact_losses: {diff: 81.0, ci_low: 51.0, ci_high: 117.0}
          violations: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
      paper: {vibration: 0.35245001531320774, vibration_measured: 0.45284131507841463, noise_floor: 0.21299084131642645,
        response: 0.23365828890178655, response_kind: force_iae_s, impact_ratio: 1.2479023460335728, force_iae_s: 0.23365828890178655,
        settling_s: 0.654128125, contact_losses: 0, violations: 0, episodes: 640, contexts: 128}
      cN:
        vibration: 0.6026160466866788
        vibration_measured: 0.6605355409767656
        noise_floor: 0.21298380489343302
        response: 8.040498802017364
        response_kind: force_iae_s
        impact_ratio: 9.673691339570036
        force_iae_s: 8.040498802017364
        settling_s: 2.3073124999999997
        contact_losses: 979
        violations: 0
        episodes: 640
        contexts: 128
        vs_table1:
          vibration: {ratio: 1.932198882511977, ci_low: 1.8383270861132712, ci_high: 2.0312691085220465}
          response: {ratio: 15.437087359668899, ci_low: 14.178354486193232, ci_high: 16.86223976914417}
          contact_losses: {diff: 979.0, ci_low: 765.9750000000001, ci_high: 1217.0750000000003}
          violations: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
    hand:
      profile:
        vibration: 0.7761651983999517
        vibration_measured: 0.8212365390691394
        noise_floor: 0.21661780324847407
        response: 0.32727422905146264
        response_kind: lag_error
        impact_ratio: 1.0
        force_iae_s: 0.0
        settling_s: 0.0
        contact_losses: 0
        violations: 0
        episodes: 160
        contexts: 32
        vs_table1:
          vibration: {ratio: 0.8045234979192952, ci_low: 0.7649871802356429, ci_high: 0.8433414167976132}
          response: {ratio: 0.9545821560305504, ci_low: 0.905650074113986, ci_high: 1.0062300634810804}
          contact_losses: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
          violations: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
      paper: {vibration: 0.9899676063567086, vibration_measured: 1.0277990952537006, noise_floor: 0.21661780324847407,
        response: 0.3568469284965207, response_kind: lag_error, impact_ratio: 1.0, force_iae_s: 0.0, settling_s: 0.0,
        contact_losses: 0, violations: 0, episodes: 160, contexts: 32}
      cN:
        vibration: 2.0619962233527978
        vibration_measured: 2.079103126903135
        noise_floor: 0.21661780324847407
        response: 0.2045432375218082
        response_kind: lag_error
        impact_ratio: 1.0
        force_iae_s: 0.0
        settling_s: 0.0
        contact_losses: 0
        violations: 0
        episodes: 160
        contexts: 32
        vs_table1:
          vibration: {ratio: 2.058901178229991, ci_low: 1.995177374388108, ci_high: 2.1247706789642162}
          response: {ratio: 0.5605988383994936, ci_low: 0.528992494013915, ci_high: 0.5929565309376766}
          contact_losses: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
          violations: {diff: 0.0, ci_low: 0.0, ci_high: 0.0}
