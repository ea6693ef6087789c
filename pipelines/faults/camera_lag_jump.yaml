# Fault injection (issue 9): default.yaml's graph with the camera's lag jumping from the rig's
# 0.1 s to 0.2 s (`lag_jump` more) for frames captured from `lag_jump_at` s on, during motion.
# fusion.ekf applies every frame at its capture time, so a longer lag costs only the newer
# frames' information; nothing is dropped while the lag stays within its `history` (0.5 s).
#
#   rig --accel--> accel (signal.accel_calibration) --+
#       --encoder--> odometry (odometry.encoder) -----+
#       --camera--> faults (faults.camera) --> camera (vision.led_tracker) ------+--> fusion (fusion.ekf) --> predictor --> eval
#       --voltage--> model (model.mflm, thesis) ------+                        --> eval_fusion
#
# Run: tipcast run pipelines/faults/camera_lag_jump.yaml --no-server --summary-json S.json --record DIR
# (fast clock; DIR gets the events, the fusion's estimate and its error against the truth).
# tests/plugins/faults/faults_pipelines_test.cpp states and checks the pass criteria.
name: faults_camera_lag_jump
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
  lag_jump_at: 5.0
  lag_jump: 0.1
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
    kind: faults.camera
    params: {lag_jump_at: "${lag_jump_at}", lag_jump: "${lag_jump}"}
    inputs: {in: rig/camera}
  camera:
    kind: vision.led_tracker
    params: {x_rest: 215, px_per_m: 2602}
    inputs: {image: faults/out}
  model:
    kind: model.mflm
    params: {preset: thesis, payload: "${payload}"}
    inputs: {voltage: rig/voltage}
  fusion:
    kind: fusion.ekf
    params: {type: 4}
    inputs:
      accel: accel/accel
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
