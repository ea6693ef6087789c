name: duplicate_node
nodes:
  gen:
    kind: basic.signal
  gen:
    kind: basic.signal
    params: {shape: noise}
