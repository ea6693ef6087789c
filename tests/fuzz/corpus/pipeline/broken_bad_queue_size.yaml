name: bad_queue_size
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gain
    inputs:
      in:
        from: gen/out
        queue: {size: 0}
