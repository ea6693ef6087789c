name: wrong_type_map
nodes:
  gen:
    kind: basic.signal
    params:
      shape: {sine: 1}
