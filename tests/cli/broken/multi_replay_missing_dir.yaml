name: multi_replay_missing_dir
# A replay whose recording is missing, a misspelt source further down and a refused
# parameter: each is reported; the input that takes a topic the replay lists is not.
nodes:
  replay:
    kind: replay.recording
    params: {dir: no_such_recording, topics: [rig/accel, rig/voltage]}
  gain:
    kind: basic.gain
    inputs: {in: rig/voltage}
  accel:
    kind: basic.probe
    inputs: {in: rigg/accel}
  dec:
    kind: basic.decimator
    params: {factor: 0}
    inputs: {in: gain/out}
