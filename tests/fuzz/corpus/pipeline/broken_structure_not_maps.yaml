name: [structure, not, maps]
args: 3
nodes:
  gen:
    kind: basic.signal
    params: [sine, 1]
  gain:
    kind: basic.gain
    inputs: [gen/out]
  other:
    kind: basic.gain
    inputs: {in: {from: gen/out, queue: 5}}
  last: basic.gain
record: [gen/out]
