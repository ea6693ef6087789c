name: duplicate_param
nodes:
  gen:
    kind: basic.signal
    params:
      amplitude: 1
      amplitude: 2
