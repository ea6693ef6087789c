name: replay_missing_dir
nodes:
  replay:
    kind: replay.recording
    params: {dir: no_such_recording}
