name: cycle
nodes:
  gen:
    kind: basic.signal
  a:
    kind: basic.gain
    inputs: {in: b/out}
  b:
    kind: basic.gain
    inputs: {in: a/out}
