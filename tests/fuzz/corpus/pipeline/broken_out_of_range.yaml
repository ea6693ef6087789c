name: out_of_range
nodes:
  gen:
    kind: basic.signal
    params:
      shape: sine
      frequency: -3
