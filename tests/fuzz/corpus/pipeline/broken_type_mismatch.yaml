name: type_mismatch
nodes:
  gen:
    kind: basic.signal
  d:
    kind: basic.delay
    params: {type: vector3}
    inputs: {in: gen/out}
