name: wrong_type_int
nodes:
  gen:
    kind: basic.signal
  dec:
    kind: basic.decimator
    params: {factor: 2.5}
    inputs: {in: gen/out}
