name: nodes_not_map
nodes:
  - gen
  - gain
