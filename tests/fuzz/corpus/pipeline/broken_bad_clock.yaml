name: bad_clock
clock: slow
nodes:
  gen: {kind: basic.signal}
