name: unterminated_arg
args:
  unit: mm
nodes:
  gen:
    kind: basic.signal
    params: {shape: "si${unit"}
