# The simulated test rig alone (issue 4): motor, platform and flexible beam, no sensors
# processing. `rig` (rig.mflm) is driven by the step input args.voltage from
# args.step_start for args.step_duration seconds (the thesis's 10 s tests, section 5.6)
# with args.payload at the tip; it publishes rig/voltage, rig/encoder, rig/truth,
# rig/accel, rig/ir_tip, rig/camera (tip LED) and rig/webcam (the upward webcam's 30 fps
# frames of the ceiling marker 2.4 m above the start).
# Record the truth (and the rest) with:
#   tipcast run pipelines/rig_only.yaml --record out/
# args.horizon is accepted as by every rig-driven pipeline (docs/pipeline-file.md#arguments-of-the-shipped-pipelines); nothing
# here predicts, so it is unused.
name: rig_only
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
    params:
      voltage: ${voltage}
      payload: ${payload}
      step_start: ${step_start}
      step_duration: ${step_duration}
