# The identification drive of issue 19 part 3: the recording `tipcast identify rig` fits a rig
# variant's constants from (voltage, encoder, camera frames, raw accelerometer), made on the
# variant before the predictors run on it. The rig alone (node `rig`, rig.mflm, like
# predictors.yaml's), driven forward and backward at two levels each with rests between (the
# dead band and the gain need two levels a way, the accelerometer bias needs rests), 20 s.
# A variant is the same `--set rig.KEY=VALUE ... args.payload=... args.seed=...` as a case of
# evaluation.yaml or tuning.yaml, minus its scenario (args.voltage_profile, rig.disturbances:
# this drive is the identification's own); use another seed than the evaluation run's.
#   tipcast run pipelines/robustness/identify_drive.yaml --record REC --set rig.platform_mass=1.7 ...
#   tipcast identify rig REC --out PRESET.yaml
#   scripts/robustness-identified.sh pipelines/robustness/evaluation.yaml OUTDIR   # the whole loop
name: robustness_identify_drive
clock: fast
duration: 20
seed: ${seed}
args:
  payload: 0.0
  seed: 1
nodes:
  rig:
    kind: rig.mflm
    params:
      payload: "${payload}"
      voltage_profile: [1.0, 2.0, 3.5, 0.0, 5.0, -2.5, 7.5, 0.0, 9.0, 3.2, 11.5, 0.0, 13.0, -1.6, 16.0, 0.0]
record:
  topics: [rig/voltage, rig/encoder, rig/camera, rig/accel, rig/truth]
