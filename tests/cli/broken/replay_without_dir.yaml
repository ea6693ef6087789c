name: replay_without_dir
# As pipelines/replay_compare.yaml without --set replay.dir: the one cause is reported,
# not the inputs that take the topics the replay would have published.
nodes:
  replay:
    kind: replay.recording
    params: {topics: [rig/accel, rig/voltage, rig/truth]}
  gain:
    kind: basic.gain
    inputs: {in: rig/voltage}
  accel:
    kind: basic.probe
    inputs: {in: rig/accel}
  score:
    kind: eval.score
    inputs: {value: gain/out, reference: rig/truth}
