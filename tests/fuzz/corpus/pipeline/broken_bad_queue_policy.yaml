name: bad_queue_policy
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs:
      in: {from: gen/out, queue: {size: 8, policy: drop_newest}}
