# compare_predictors.yaml fed from a recording instead of the rig (docs/pipeline-file.md#the-shipped-pipelines): the
# replay publishes the recorded rig/accel, rig/camera, rig/encoder, rig/voltage and
# rig/truth under their names, so the same processing graph runs on them. The predictors
# take the recorded voltage (held over the horizon) instead of a known schedule.
# Each predictor's guard (`guard`, default true: issue 19) scores its predictions against the
# camera frames and falls back to zero or the recent damped oscillation where its model does not fit.
#
#   tipcast run pipelines/rig_only.yaml --record REC
#   tipcast run pipelines/replay_compare.yaml --set replay.dir=REC --summary-json S.json
#
# Camera calibration: args.camera_px_per_m (2602); the LED's rest column is learned while the
# platform is still at the start of the recording, unless args.camera_x_rest is given
# together with args.camera_learn_rest=false.
name: replay_compare
clock: fast
duration: 25
seed: 1
args:
  payload: 0.0
  horizon: 0.15
  camera_px_per_m: 2602
  camera_x_rest: 215
  camera_learn_rest: true
nodes:
  replay:
    kind: replay.recording
    params: {topics: [rig/accel, rig/camera, rig/encoder, rig/voltage, rig/truth]}
  accel:
    kind: signal.accel_calibration
    inputs: {raw: rig/accel}
  odometry:
    kind: odometry.encoder
    inputs: {count: rig/encoder}
  camera:
    kind: vision.led_tracker
    params: {x_rest: "${camera_x_rest}", px_per_m: "${camera_px_per_m}", learn_rest: "${camera_learn_rest}"}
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
      horizon: "${horizon}"
      payload: "${payload}"
    inputs: {camera: camera/deflection, voltage: rig/voltage}
  ekf3_mbp:
    kind: predict.ekf_model_based
    params:
      type: 3
      horizon: "${horizon}"
      payload: "${payload}"
    inputs: {estimate: fusion3/estimate, voltage: rig/voltage, camera: camera/deflection}  # camera: the guard's delayed truth
  ekf4_mbp:
    kind: predict.ekf_model_based
    params:
      type: 4
      horizon: "${horizon}"
      payload: "${payload}"
    inputs: {estimate: fusion4/estimate, voltage: rig/voltage, camera: camera/deflection}  # camera: the guard's delayed truth
  modal:
    kind: predict.modal
    params:
      horizon: "${horizon}"
      payload: "${payload}"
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
