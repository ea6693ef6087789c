name: missing_required
nodes:
  replay:
    kind: replay.recording
    params: {speed: 2}
