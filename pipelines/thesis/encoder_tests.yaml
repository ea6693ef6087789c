# Encoder odometry on the moving platform (issue 5; thesis sections 3.3.5 II, 4.3.2): rig.mflm
# drives for args.step_duration at a speed set by args.voltage (1.19 V ~ 32 mm/s, 2.59 V ~
# 100 mm/s, 3.53 V ~ 146 mm/s, 6.0 V ~ 266 mm/s, the thesis's four speeds), and
# odometry.encoder turns the wheel's count into the platform's displacement and velocity.
#
#   eval_position   displacement against the true platform position (truth base_d): the
#                   wheel's count misses lost counts, gear compliance and backlash
#   eval_velocity   velocity (D.10's rule, 20 ms window) against the true platform velocity
#
# The thesis repeats each speed 8 times; repeatability over seeds:
#   tipcast sweep pipelines/thesis/encoder_tests.yaml --grid args.voltage=1.19,2.59,3.53,6.0 --grid args.seed=1,2,3,4,5,6,7,8 --out results/encoder
name: encoder_tests
clock: fast
duration: 6
seed: ${seed}
args:
  voltage: 2.59
  payload: 0.0
  seed: 1
  horizon: 0.15
  step_start: 0.5
  step_duration: 4
nodes:
  rig:
    kind: rig.mflm
    params:
      voltage: ${voltage}
      payload: ${payload}
      step_start: ${step_start}
      step_duration: ${step_duration}
  encoder:
    kind: odometry.encoder
    inputs: {count: rig/encoder}
  eval_position:
    kind: eval.score
    params: {field: base_d}
    inputs: {value: encoder/position, reference: rig/truth}
  eval_velocity:
    kind: eval.score
    params: {field: base_v}
    inputs: {value: encoder/velocity, reference: rig/truth}
record: {topics: [rig/truth, encoder/position, encoder/velocity]}
