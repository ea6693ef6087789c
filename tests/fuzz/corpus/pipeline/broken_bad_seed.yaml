name: bad_seed
seed: -1
nodes:
  gen: {kind: basic.signal, params: {shape: noise}}
