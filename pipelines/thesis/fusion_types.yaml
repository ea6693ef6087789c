# The thesis's five EKF fusion types side by side (section 5.2.1, results 6.4): the same
# conditioned sensors and model feed ekf1 ... ekf5, each estimate scored against the truth
# at its own time.
#
#   tipcast run pipelines/thesis/fusion_types.yaml --summary-json S.json
name: fusion_types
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
  ekf1:
    kind: fusion.ekf
    params: {type: 1}
    inputs:
      accel: accel/accel
      camera: camera/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  ekf2:
    kind: fusion.ekf
    params: {type: 2}
    inputs:
      accel: accel/accel
      camera: camera/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  ekf3:
    kind: fusion.ekf
    params: {type: 3}
    inputs:
      accel: accel/accel
      camera: camera/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  ekf4:
    kind: fusion.ekf
    params: {type: 4}
    inputs:
      accel: accel/accel
      camera: camera/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  ekf5:
    kind: fusion.ekf
    params: {type: 5}
    inputs:
      accel: accel/accel
      camera: camera/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  eval_ekf1:
    kind: eval.estimate_error
    params: {warmup: 0.5}
    inputs: {value: ekf1/estimate, reference: rig/truth}
  eval_ekf2:
    kind: eval.estimate_error
    params: {warmup: 0.5}
    inputs: {value: ekf2/estimate, reference: rig/truth}
  eval_ekf3:
    kind: eval.estimate_error
    params: {warmup: 0.5}
    inputs: {value: ekf3/estimate, reference: rig/truth}
  eval_ekf4:
    kind: eval.estimate_error
    params: {warmup: 0.5}
    inputs: {value: ekf4/estimate, reference: rig/truth}
  eval_ekf5:
    kind: eval.estimate_error
    params: {warmup: 0.5}
    inputs: {value: ekf5/estimate, reference: rig/truth}
