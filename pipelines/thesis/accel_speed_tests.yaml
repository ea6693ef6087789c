# Accelerometer displacement error against speed (thesis sections 3.1.7, 4.1.5-4.1.6,
# Fig. 4.16): the tip accelerometer carried 0.8 m along a straight track (the KUKA robot's
# tip) at args.speed, its x axis (along the path; the thesis used y) calibrated (eq. 3.1), low-pass
# filtered (D.8's design at the real 11 kHz), cleared of walking bias (D.9) and double
# integrated (D.7, no platform velocity: the carriage is the platform), scored against the
# carriage's true position. The thesis ran 5 cm/s to 2 m/s, 25 repetitions each:
#   tipcast sweep pipelines/thesis/accel_speed_tests.yaml --grid args.speed=0.05,0.15,0.25,0.5,1,2 \
#     --grid args.seed=1,2,...,25 --jobs 2 --out results/
# The score covers the rest before the start (1 s) and the travel, not the rest after it
# (track truth_after_stop: false), as the thesis's errors are "at the end of the 0.8 m travel"
# (section 4.1.5): eval's max_abs_m is the largest position error over that span (for a drift,
# the error at the stop), rmse_m the RMS over it (Fig. 4.16's RMS errors). Scoring a fixed 20 s
# instead carries the velocity error left at the stop on to 20 s, longer the faster the run
# (docs/results/accel_speed_tests.md: that made the error rise with speed).
# The track moves as the KUKA's linear move (args.profile s_curve): the acceleration ramps at
# args.jerk up to at most args.acceleration, so 1 m/s has no constant-acceleration phase and
# 2 m/s a short one (10^2 / 66.7 = 1.5 m/s between them), as section 4.1.5 describes.
# (`--set args.profile=trapezoid --set args.acceleration=5` gives the constant-acceleration
# profile the first version used; 2 m/s needs at least speed^2 / 0.8 = 5 m/s^2.)
# (docs/results/accel_speed_tests.md has the table and the commands regenerating it.)
name: accel_speed_tests
clock: fast
duration: 20
seed: ${seed}
args:
  speed: 0.25
  acceleration: 10.0
  profile: s_curve
  jerk: 66.7
  seed: 1
nodes:
  track:
    kind: rig.linear_track
    params: {speed: "${speed}", acceleration: "${acceleration}", profile: "${profile}", jerk: "${jerk}",
             truth_after_stop: false}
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
