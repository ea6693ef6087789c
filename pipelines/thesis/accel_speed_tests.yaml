# Accelerometer displacement error against speed (thesis sections 3.1.7, 4.1.5-4.1.6,
# Fig. 4.16): the tip accelerometer carried 0.8 m along a straight track (the KUKA robot's
# tip) at args.speed, its x axis (along the path; the thesis used y) calibrated (eq. 3.1), low-pass
# filtered (D.8's design at the real 11 kHz), cleared of walking bias (D.9) and double
# integrated (D.7, no platform velocity: the carriage is the platform), scored against the
# carriage's true position. The thesis ran 5 cm/s to 2 m/s, 25 repetitions each:
#   tipcast sweep pipelines/thesis/accel_speed_tests.yaml --grid args.speed=0.05,0.15,0.25,0.5,1,2 \
#     --grid args.seed=1,2,...,25 --jobs 2 --out results/
# eval's max_abs_m is the largest position error over the run, which for a drifting double
# integral is the error at the end of the 20 s; rmse_m the RMS over it. The track accelerates
# at args.acceleration (2 m/s^2; 2 m/s needs speed^2 / 0.8 = 5 m/s^2, so the sweep uses 5).
# (docs/results/accel_speed_tests.md has the table and the commands regenerating it.)
name: accel_speed_tests
clock: fast
duration: 20
seed: ${seed}
args:
  speed: 0.25
  acceleration: 5.0
  seed: 1
nodes:
  track:
    kind: rig.linear_track
    params: {speed: "${speed}", acceleration: "${acceleration}"}
  cal:
    kind: signal.accel_calibration
    inputs: {raw: track/accel}
  lp:
    kind: signal.lowpass
    params: {type: vector3, order: 2, cutoff: 22}
    inputs: {in: cal/accel}
  wb:
    kind: signal.walking_bias
    params: {type: vector3}
    inputs: {in: lp/out}
  disp:
    kind: signal.displacement
    params: {axis: x, mean_window: 0, publish_every: 11}
    inputs: {accel: wb/out}
  position:
    kind: basic.gain
    params: {gain: -1.0}
    inputs: {in: disp/displacement}
  eval:
    kind: eval.score
    params: {field: base_d}
    inputs: {value: position/out, reference: track/truth}
