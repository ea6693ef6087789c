name: set_misspelt_node
nodes:
  gen:
    kind: basic.signal
  fusion:
    kind: basic.gain
    inputs: {in: gen/out}
