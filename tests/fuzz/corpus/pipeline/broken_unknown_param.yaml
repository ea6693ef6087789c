name: unknown_param
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    params: {gian: 2}
    inputs: {in: gen/out}
