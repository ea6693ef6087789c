name: unknown_top_key
durration: 3
nodes:
  gen: {kind: basic.signal}
