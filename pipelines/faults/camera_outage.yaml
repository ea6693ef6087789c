# Fault injection (issue 9): default.yaml's graph with the camera's frames withheld for
# `outage_duration` s from `outage_start` (3 s from 5 s: in the middle of the platform's
# motion, which runs from 1 to 11 s). fusion.ekf reports the outage after its `outage` (0.5 s)
# and fills with the model meanwhile (type 4); the frames' return is an event too.
#
#   rig --accel--> accel (signal.accel_calibration) --+
#       --encoder--> odometry (odometry.encoder) -----+
#       --camera--> faults (faults.camera) --> camera (vision.led_tracker) ------+--> fusion (fusion.ekf) --> predictor --> eval
#       --voltage--> model (model.mflm, thesis) ------+                        --> eval_fusion
#
# Run: tipcast run pipelines/faults/camera_outage.yaml --no-server --summary-json S.json --record DIR
# (fast clock; DIR gets the events, the fusion's estimate and its error against the truth).
# tests/plugins/faults/faults_pipelines_test.cpp states and checks the pass criteria.
name: faults_camera_outage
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
  outage_start: 5.0
  outage_duration: 3.0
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
    params: {outage_start: "${outage_start}", outage_duration: "${outage_duration}"}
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
