name: bad_on_error
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs: {in: gen/out}
    on_error: ignore
