name: wrong_type
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    params:
      gain: twice
    inputs: {in: gen/out}
