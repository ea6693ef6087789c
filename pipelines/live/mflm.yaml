# The real rig (issue 8): the hardware version of pipelines/default.yaml. The simulated
# rig's outputs come from device nodes instead (docs/devices.md):
#
#   motor   devices.arduino_motor  the Arduino of thesis Appendix E.1 on args.arduino:
#                                  motor/voltage, motor/encoder (X2, as D.10) - rig/voltage, rig/encoder
#   adc     devices.serial_adc     the tip MMA7260Q through a serial ADC on args.adc:
#                                  adc/accel (raw volts, 11 kHz)             - rig/accel
#   camera  devices.camera         the tip-LED camera (args.camera):  camera/image - rig/camera
#   webcam  devices.camera         the upward webcam (args.webcam):   webcam/image - rig/webcam
#
# and the step input of args.voltage from args.step_start for args.step_duration (the
# thesis's 10 s tests, section 5.6.2) drives the motor. There is no truth on the real rig,
# so nothing is scored (no eval node).
#
# The processing is default.yaml's: accelerometer calibration (eq. 3.1), the platform
# velocity from the encoder (eq. 3.12, D.10), the LED tracker (rest column learned at the
# start), the thesis's MFLM model driven by the commanded voltage, EKF fusion type 4 and the
# type-4 EKF model-based predictor (fed the commanded voltage, held over the horizon, as
# the live rig has no schedule known in advance); plus the accelerometer-only displacement
# (D.7) and the ceiling marker for monitoring.
#
# Needs the hardware (and clock: realtime); `tipcast validate` passes without it:
#   tipcast run pipelines/live/mflm.yaml --set args.arduino=/dev/serial/by-id/usb-Arduino... \
#       --set args.adc=/dev/ttyACM1 --set args.camera=/dev/video0 --set args.webcam=/dev/video1
name: live_mflm
clock: realtime
duration: 3600
seed: ${seed}
args:
  arduino: /dev/ttyACM0
  adc: /dev/ttyACM1
  camera: /dev/video0
  webcam: /dev/video1
  voltage: 2.68
  payload: 0.0
  seed: 1
  horizon: 0.15
  step_start: 1.0
  step_duration: 10.0
server:
  listen: 127.0.0.1:8765
nodes:
  # --- sources: the rig's hardware ---
  step:
    kind: basic.signal
    params: {shape: step, amplitude: "${voltage}", step_time: "${step_start}", step_duration: "${step_duration}", rate: 10}
  motor:
    kind: devices.arduino_motor
    params: {device: "${arduino}", baud: 9600, supply: 6.03, decoding: x2}
    inputs: {voltage: step/out}
  adc:
    kind: devices.serial_adc
    params: {device: "${adc}", format: binary, adc_bits: 12, vref: 3.3, rate: 11000}
  camera:
    kind: devices.camera
    params: {device: "${camera}", assumed_exposure: 0.016}
  webcam:
    kind: devices.camera
    params: {device: "${webcam}", assumed_exposure: 0.033}
  # --- processing, as in default.yaml ---
  accel_calibration:
    kind: signal.accel_calibration
    inputs: {raw: adc/accel}
  odometry:
    kind: odometry.encoder
    params: {counts_per_rev: 2248.8, wheel_diameter: 0.065}
    inputs: {count: motor/encoder}
  displacement:
    kind: signal.displacement
    inputs: {accel: accel_calibration/accel, velocity: odometry/velocity}
  led:
    kind: vision.led_tracker
    params: {px_per_m: 2602, learn_rest: true}
    inputs: {image: camera/image}
  marker:
    kind: vision.ceiling_marker
    inputs: {image: webcam/image}
  model:
    kind: model.mflm
    params: {preset: thesis, payload: "${payload}"}
    inputs: {voltage: motor/voltage}
  fusion:
    kind: fusion.ekf
    params: {type: 4}
    inputs:
      accel: accel_calibration/accel
      camera: led/deflection
      velocity: odometry/velocity
      model: model/deflection
      model_acceleration: model/acceleration
  predictor:
    kind: predict.ekf_model_based
    params: {type: 4, horizon: "${horizon}", payload: "${payload}"}
    inputs: {estimate: fusion/estimate, voltage: motor/voltage}
