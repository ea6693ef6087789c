name: multi_replay_unlisted_topics
# The replay lists no topics and its recording is missing, so what it would publish is
# unknown: rig/* may be recorded topics, rigg/* is a typo of the source the others use.
nodes:
  replay:
    kind: replay.recording
    params: {dir: no_such_recording}
  gain:
    kind: basic.gian
    inputs: {in: rig/voltage}
  accel:
    kind: basic.probe
    inputs: {in: rig/accel}
  accel2:
    kind: basic.probe
    inputs: {in: rigg/accel}
  score:
    kind: eval.score
    inputs: {value: gain/out}
