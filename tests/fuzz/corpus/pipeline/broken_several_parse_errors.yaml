name: several_parse_errors
seed: lots
clock: sometimes
nodes:
  gen:
    kind: basic.signal
    on_error: retry
  gain:
    kind: basic.gain
    inputs: {in: gen}
duration: 0
