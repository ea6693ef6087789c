# tipcast's main job (docs/pipeline-file.md#the-shipped-pipelines): the simulated rig, its sensors conditioned, EKF
# fusion type 4 feeding the type-4 EKF model-based predictor 0.15 s ahead, both scored live
# against the rig's truth, streamed on 127.0.0.1:8765, paced to the wall clock.
#
#   rig --accel--> accel (signal.accel_calibration) --+
#       --encoder--> odometry (odometry.encoder) -----+
#       --camera--> camera (vision.led_tracker) ------+--> fusion (fusion.ekf) --> predictor --> eval
#       --voltage--> model (model.mflm, thesis) ------+                        --> eval_fusion
#
# Switch the fusion type while it runs (`/fusion/type` over the server, 1-5) or with
# --set fusion.type=N; change the horizon with --set args.horizon=S. args.drive: step (the
# voltage step, as below) or cycle (a repeating 40 s cycle of steps, stops and reversals, which
# `make run` uses with --forever); the predictor is given the same input as the rig.
name: default
clock: realtime
duration: 25
seed: ${seed}
args:
  voltage: 2.68
  payload: 0.0
  seed: 1
  horizon: 0.15
  step_start: 1.0
  step_duration: 10.0
  drive: step
server:
  listen: 127.0.0.1:8765
nodes:
  rig:
    kind: rig.mflm
    params: {voltage: "${voltage}", payload: "${payload}", step_start: "${step_start}", step_duration: "${step_duration}",
             drive: "${drive}"}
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
  fusion:
    kind: fusion.ekf
    params: {type: 4, recalculation: true, payload: "${payload}"}  # section 6.4.3's windowed recalculation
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
      drive: "${drive}"
    inputs: {estimate: fusion/estimate}
  eval:
    kind: eval.prediction_error
    params: {warmup: 0.5}
    inputs: {value: predictor/prediction, reference: rig/truth}
  eval_fusion:
    kind: eval.estimate_error
    params: {warmup: 0.5}
    inputs: {value: fusion/estimate, reference: rig/truth}
