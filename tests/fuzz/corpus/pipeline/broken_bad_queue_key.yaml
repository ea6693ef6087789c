name: bad_queue_key
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs:
      in: {from: gen/out, queue: {length: 4}}
