# The thesis's own platform and beam model, alone: no rig, no sensors (docs/pipeline-file.md#the-shipped-pipelines).
#
# A step voltage (args.voltage from args.step_start for args.step_duration seconds, as
# the thesis's 10 s tests) drives `model` (model.mflm): eq. 3.48 with the load torque of
# eq. 3.39 as Appendix D.11 computes it, Table 4.4 and 5.3 constants, driving the beam of
# eq. 3.128 with the Table 5.1 constants. Outputs `model/velocity` (m/s) and
# `model/deflection` (m). Record them with:
#   tipcast run pipelines/thesis/platform_model.yaml --record out/
name: platform_model
clock: fast
duration: 14
seed: 1
args:
  voltage: 2.68
  payload: 0.0
  step_start: 1.0
  step_duration: 10.0
nodes:
  voltage:
    kind: basic.signal
    params:
      shape: step
      amplitude: ${voltage}
      step_time: ${step_start}
      step_duration: ${step_duration}
      rate: 1000
  model:
    kind: model.mflm
    params: {preset: thesis, payload: "${payload}"}
    inputs: {voltage: voltage/out}
