name: malformed_ref
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs: {in: gen}
