# The robustness sweep of issue 19: the predictors of pipelines/thesis/compare_predictors.yaml
# (same node and eval names) on rig variants they were not tuned on. Unlike the thesis's
# pipeline, every predictor gets the measured motor voltage (`voltage: rig/voltage`): a
# variant's scenario (args.voltage_profile, rig.disturbances) is not known to them in advance,
# unless `--set args.voltage_lookahead=schedule` tells them the profile as a planned drive
# (the disturbances never; give the drive as args.voltage_profile, not rig.voltage_profile, so
# that the rig and the predictors get the same); and each gets the camera's deflection (the
# delayed truth their guards watch).
# The variants are the cases of tuning.yaml (12, may be tuned on) and evaluation.yaml (36,
# only measured), written by scripts/make-rig-variants.py; results in docs/results/robustness.md.
#
#   python3 scripts/make-rig-variants.py      # rewrites tuning.yaml and evaluation.yaml (fixed seeds)
#   tipcast sweep pipelines/robustness/predictors.yaml --cases pipelines/robustness/evaluation.yaml \
#       --jobs 2 --out DIR                    # DIR/summary.md, DIR/distribution.csv
#   tipcast sweep ... --set args.voltage_lookahead=schedule ...   # the same, the drive planned
#   tipcast run pipelines/robustness/predictors.yaml --set rig.first_mode_frequency=1.5 ...   # one variant
name: robustness_predictors
clock: fast
duration: 25
seed: ${seed}
args:
  voltage: 2.68
  payload: 0.0
  seed: 1
  horizon: 0.15
  step_start: 1.0
  step_duration: 10.0
  voltage_profile: []       # the scenario's drive [t0, V0, t1, V1, ...]; empty: the step
  profile_interpolation: hold  # hold or linear, for the rig and the predictors alike
  voltage_lookahead: hold   # what the predictors assume over their horizon (hold or schedule)
nodes:
  rig:
    kind: rig.mflm
    params: {voltage: "${voltage}", payload: "${payload}", step_start: "${step_start}", step_duration: "${step_duration}",
             voltage_profile: "${voltage_profile}", profile_interpolation: "${profile_interpolation}"}
  accel:
    kind: signal.accel_calibration
    inputs: {raw: rig/accel}
  odometry:
    kind: odometry.encoder
    inputs: {count: rig/encoder}
  camera:
    kind: vision.led_tracker
    params: {x_rest: 215, px_per_m: 2602}
    inputs: {image: rig/camera}
  model:
    kind: model.mflm
    params: {preset: thesis, payload: "${payload}"}
    inputs: {voltage: rig/voltage}
  fusion3:
    kind: fusion.ekf
    params: {type: 3}
    inputs: {accel: accel/accel, camera: camera/deflection, velocity: odometry/velocity}
  fusion4:
    kind: fusion.ekf
    params: {type: 4, recalculation: true, payload: "${payload}"}
    inputs:
      accel: accel/accel
      camera: camera/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  mbp:
    kind: predict.model_based
    params:
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
      voltage_profile: "${voltage_profile}"
      profile_interpolation: "${profile_interpolation}"
      voltage_lookahead: "${voltage_lookahead}"
    inputs: {camera: camera/deflection, voltage: rig/voltage}
  ekf3_mbp:
    kind: predict.ekf_model_based
    params:
      type: 3
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
      voltage_profile: "${voltage_profile}"
      profile_interpolation: "${profile_interpolation}"
      voltage_lookahead: "${voltage_lookahead}"
    inputs: {estimate: fusion3/estimate, voltage: rig/voltage, camera: camera/deflection}
  ekf4_mbp:
    kind: predict.ekf_model_based
    params:
      type: 4
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
      voltage_profile: "${voltage_profile}"
      profile_interpolation: "${profile_interpolation}"
      voltage_lookahead: "${voltage_lookahead}"
    inputs: {estimate: fusion4/estimate, voltage: rig/voltage, camera: camera/deflection}
  modal:
    kind: predict.modal
    params:
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
      voltage_profile: "${voltage_profile}"
      profile_interpolation: "${profile_interpolation}"
      voltage_lookahead: "${voltage_lookahead}"
    inputs: {accel: accel/accel, position: odometry/position, camera: camera/deflection, voltage: rig/voltage}
  eval_mbp:
    kind: eval.prediction_error
    params: {warmup: 0.5}
    inputs: {value: mbp/prediction, reference: rig/truth}
  eval_ekf3_mbp:
    kind: eval.prediction_error
    params: {warmup: 0.5}
    inputs: {value: ekf3_mbp/prediction, reference: rig/truth}
  eval_ekf4_mbp:
    kind: eval.prediction_error
    params: {warmup: 0.5}
    inputs: {value: ekf4_mbp/prediction, reference: rig/truth}
  eval_modal:
    kind: eval.prediction_error
    params: {warmup: 0.5}
    inputs: {value: modal/prediction, reference: rig/truth}
