# tipcast's main job (contract section 4).
#
# Until the simulated rig, the fusion and the predictors exist (issues 4 and 6), this
# pipeline shows the runtime working with basic nodes: a test "deflection" (a 2 Hz sine
# of 10 mm, in metres) stands in for the rig's truth, a gain stands in for the fusion,
# and a delay that retimes each value `horizon` seconds ahead stands in for the predictor
# (a "persistence" forecast: the tip will be where it is now). `eval` scores that
# forecast against the truth, so the summary shows what a predictor has to beat.
name: default
clock: realtime
duration: 25
seed: ${seed}
args:
  voltage: 2.68
  payload: 0.0
  seed: 1
  horizon: 0.15
  step_start: 1.0
  step_duration: 10.0
server:
  listen: 127.0.0.1:8765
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
    params: {delay: "${horizon}", retime: true}
    inputs: {in: fusion/out}
  eval:
    kind: eval.score
    inputs: {value: predictor/out, reference: rig/out}
