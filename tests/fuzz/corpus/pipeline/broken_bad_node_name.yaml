name: bad_node_name
nodes:
  my gen:
    kind: basic.signal
