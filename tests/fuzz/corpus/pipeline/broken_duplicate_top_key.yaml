name: duplicate_top_key
duration: 1
nodes:
  gen: {kind: basic.signal}
duration: 2
