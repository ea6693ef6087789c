name: unknown_kind
nodes:
  gen:
    kind: basic.signal
  gain:
    kind: basic.gian
    inputs: {in: gen/out}
