name: unconnected_input
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    params: {gain: 2}
