name: unknown_input_name
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs: {inn: gen/out}
