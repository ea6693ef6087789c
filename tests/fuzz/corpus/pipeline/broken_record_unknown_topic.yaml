name: record_unknown_topic
record:
  topics: [gen/out, gain/out]
nodes:
  gen:
    kind: basic.signal
