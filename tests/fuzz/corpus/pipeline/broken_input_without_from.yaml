name: input_without_from
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs:
      in: {form: gen/out}
