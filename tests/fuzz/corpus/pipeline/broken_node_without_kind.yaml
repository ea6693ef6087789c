name: node_without_kind
nodes:
  gen:
    params: {shape: noise}
