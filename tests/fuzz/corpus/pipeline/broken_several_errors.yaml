name: several_errors
nodes:
  gen:
    kind: basic.signal
    params: {shape: square, rate: 0}
  gain:
    kind: basic.gian
    inputs: {in: gen/out}
  d:
    kind: basic.delay
    params: {delay: -1}
    inputs: {in: nowhere/out}
  probe:
    kind: basic.probe
