name: unknown_node_key
nodes:
  gen:
    kind: basic.signal
    parms: {shape: noise}
