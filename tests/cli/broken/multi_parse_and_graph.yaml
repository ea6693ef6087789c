name: multi_parse_and_graph
# What the parser refuses and what the graph's checks find, reported together; the
# parser's refusals are not reported again as their consequences (gain's input is not
# "not connected", d's delay is not "expects number, got '${dleay}'").
clock: sometimes
nodes:
  gen:
    kind: basic.signal
    params: [shape, sine]
  gain:
    kind: basic.gain
    inputs: {in: gen}
  probe:
    kind: basic.prob
    inputs: {in: gain/out}
  d:
    kind: basic.delay
    params: {delay: "${dleay}"}
    inputs: {in: gain/out}
