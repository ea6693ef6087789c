# The thesis's three predictors side by side at the 0.15 s predict-ahead point (section 5.9,
# results 6.5, Table 6.1): model-based (D.13), EKF type 3 model-based (D.14) and EKF type 4
# model-based (D.15), each scored against the rig's truth at its target time; and `modal`,
# tipcast's predictor beyond the thesis (predict.modal: one EKF over the beam's first mode
# and the platform, frequency, damping, bias and camera offset learned online).
#
#   tipcast run pipelines/thesis/compare_predictors.yaml --summary-json S.json
#   tipcast sweep pipelines/thesis/compare_predictors.yaml --grid args.voltage=0.67,1.34,2.01,2.68,3.35 \
#       --grid args.payload=0,0.01,0.03,0.05,0.07 --jobs 2 --out DIR
name: compare_predictors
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
nodes:
  rig:
    kind: rig.mflm
    params: {voltage: "${voltage}", payload: "${payload}", step_start: "${step_start}", step_duration: "${step_duration}"}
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
    params: {type: 4, recalculation: true, payload: "${payload}"}  # section 6.4.3's windowed recalculation
    inputs:
      accel: accel/accel
      camera: camera/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  mbp:
    kind: predict.model_based
    params:
      guard: false  # the thesis's algorithm exactly (issue 19: the guard is on by default elsewhere)
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
    inputs: {camera: camera/deflection}
  ekf3_mbp:
    kind: predict.ekf_model_based
    params:
      guard: false  # the thesis's algorithm exactly (issue 19: the guard is on by default elsewhere)
      type: 3
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
    inputs: {estimate: fusion3/estimate, camera: camera/deflection}  # the camera: the guard's delayed truth (off here)
  ekf4_mbp:
    kind: predict.ekf_model_based
    params:
      guard: false  # the thesis's algorithm exactly (issue 19: the guard is on by default elsewhere)
      type: 4
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
    inputs: {estimate: fusion4/estimate, camera: camera/deflection}
  modal:
    kind: predict.modal
    params:
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
    inputs: {accel: accel/accel, position: odometry/position, camera: camera/deflection}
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
