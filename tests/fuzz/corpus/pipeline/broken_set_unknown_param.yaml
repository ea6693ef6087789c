name: set_unknown_param
args:
  amplitude: 1.0
nodes:
  gen:
    kind: basic.signal
    params: {amplitude: "${amplitude}"}
  gain:
    kind: basic.gain
    params: {gain: 2}
    inputs: {in: gen/out}
