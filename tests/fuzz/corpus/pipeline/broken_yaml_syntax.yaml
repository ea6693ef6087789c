name: yaml_syntax
nodes:
  gen: {kind: basic.signal, params: [1, 2}
