name: negative_duration
duration: -5
nodes:
  gen: {kind: basic.signal}
