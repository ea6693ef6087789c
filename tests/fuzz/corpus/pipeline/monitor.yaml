# The monitoring server's test pipeline: the node names of the main job (rig, fusion,
# predictor, eval) on basic nodes whose parameters can change while running, so the
# server's tests do not depend on the rig and fusion plugins.
name: monitor_test
clock: realtime
duration: 600
nodes:
  rig:
    kind: basic.signal
    params: {shape: sine, amplitude: 0.01, frequency: 2.0, rate: 1000}
  fusion:
    kind: basic.gain
    params: {gain: 1.0}
    inputs: {in: rig/out}
  predictor:
    kind: basic.delay
    params: {delay: 0.15, retime: true}
    inputs: {in: fusion/out}
  eval:
    kind: eval.score
    inputs: {value: predictor/out, reference: rig/out}
