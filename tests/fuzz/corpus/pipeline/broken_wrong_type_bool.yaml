name: wrong_type_bool
nodes:
  gen:
    kind: basic.signal
  d:
    kind: basic.delay
    params: {retime: maybe}
    inputs: {in: gen/out}
