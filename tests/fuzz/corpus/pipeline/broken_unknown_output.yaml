name: unknown_output
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs:
      in: gen/outt
