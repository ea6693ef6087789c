# Fault injection (issue 9): default.yaml's graph with the calibrated accelerometer spoiled,
# one fault at a time while the platform moves (1-11 s) and after: the x axis saturating at
# `limit` m/s^2 all run long (the rig's x peaks near 3 m/s^2; about 1 % of the samples are
# beyond 1.5), as a sensor of that range would (fusion.ekf, told the range by `accel_limit`,
# takes readings at it as saturated and counts them), a burst
# of `nan_count` NaN samples at `nan_start` (the runtime refuses to publish them: counted),
# the x axis stuck for `stuck_duration` s at `stuck_start`, `backwards_count` samples
# `backwards_step` s early at `backwards_at` (fusion.ekf drops them: counted), and the rate
# divided by `decimate` from `decimate_from` (11 kHz to 2.75 kHz).
#
#   rig --accel--> accel (signal.accel_calibration) --> faults (faults.accel) --+
#       --encoder--> odometry (odometry.encoder) -----+
#       --camera--> camera (vision.led_tracker) ------+--> fusion (fusion.ekf) --> predictor --> eval
#       --voltage--> model (model.mflm, thesis) ------+                        --> eval_fusion
#
# Run: tipcast run pipelines/faults/accel_faults.yaml --no-server --summary-json S.json --record DIR
# (fast clock; DIR gets the events, the fusion's estimate and its error against the truth).
# tests/plugins/faults/faults_pipelines_test.cpp states and checks the pass criteria.
name: faults_accel_faults
clock: fast
duration: 25
seed: ${seed}
server:
  listen: 127.0.0.1:0
record:
  topics: [runtime/events, eval_fusion/error, fusion/estimate]
args:
  voltage: 2.68
  payload: 0.0
  seed: 1
  horizon: 0.15
  step_start: 1.0
  step_duration: 10.0
  limit: 1.5
  accel_limit: 1.49
  nan_start: 3.0
  nan_count: 1100
  stuck_start: 5.0
  stuck_duration: 0.5
  backwards_at: 7.0
  backwards_count: 50
  backwards_step: 0.01
  decimate: 4
  decimate_from: 9.0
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
  faults:
    kind: faults.accel
    params:
      limit: "${limit}"
      limit_axes: x
      nan_start: "${nan_start}"
      nan_count: "${nan_count}"
      stuck_axis: x
      stuck_start: "${stuck_start}"
      stuck_duration: "${stuck_duration}"
      backwards_at: "${backwards_at}"
      backwards_count: "${backwards_count}"
      backwards_step: "${backwards_step}"
      decimate: "${decimate}"
      decimate_from: "${decimate_from}"
    inputs: {in: accel/accel}
  camera:
    kind: vision.led_tracker
    params: {x_rest: 215, px_per_m: 2602}
    inputs: {image: rig/camera}
  model:
    kind: model.mflm
    params: {preset: thesis, payload: "${payload}"}
    inputs: {voltage: rig/voltage}
  fusion:
    kind: fusion.ekf
    params: {type: 4, accel_limit: "${accel_limit}"}
    inputs:
      accel: faults/out
      camera: camera/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  predictor:
    kind: predict.ekf_model_based
    params:
      type: 4
      horizon: "${horizon}"
      voltage: "${voltage}"
      payload: "${payload}"
      step_start: "${step_start}"
      step_duration: "${step_duration}"
    inputs: {estimate: fusion/estimate}
  eval:
    kind: eval.prediction_error
    params: {warmup: 0.5}
    inputs: {value: predictor/prediction, reference: rig/truth}
  eval_fusion:
    kind: eval.estimate_error
    params: {warmup: 0.5}
    inputs: {value: fusion/estimate, reference: rig/truth}
