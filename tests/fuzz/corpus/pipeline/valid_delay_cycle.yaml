name: loop
duration: 1
nodes:
  src: {kind: basic.signal, params: {shape: step, step_time: 0.5}}
  sum: {kind: basic.gain, inputs: {in: z/out}}
  z: {kind: basic.delay, params: {delay: 0.001, retime: true}, inputs: {in: sum/out}}
  p: {kind: basic.probe, params: {monotonic: false}, inputs: {in: src/out}}
