name: undefined_arg
args:
  gain: 2
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    params: {gain: "${gian}"}
    inputs: {in: gen/out}
