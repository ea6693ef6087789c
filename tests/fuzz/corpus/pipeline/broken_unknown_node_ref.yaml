name: unknown_node_ref
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs: {in: gne/out}
