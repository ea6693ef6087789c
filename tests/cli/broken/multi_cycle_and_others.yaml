name: multi_cycle_and_others
# A refused parameter, a cycle and a type mismatch, all reported at once.
nodes:
  gen:
    kind: basic.signal
  a:
    kind: basic.gain
    params: {gian: 2}
    inputs: {in: b/out}
  b:
    kind: basic.gain
    inputs: {in: a/out}
  d:
    kind: basic.delay
    params: {type: vector3}
    inputs: {in: gen/out}
