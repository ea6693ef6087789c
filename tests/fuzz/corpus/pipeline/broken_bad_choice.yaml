name: bad_choice
nodes:
  gen:
    kind: basic.signal
    params: {shape: square}
