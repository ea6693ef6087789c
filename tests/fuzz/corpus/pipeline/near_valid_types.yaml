nodes:
  gen: {kind: basic.signal, params: {shape: noise, rate: 1e3, stop: 0.5}}
  d: {kind: basic.delay, params: {type: count, delay: 1e-3}, inputs: {in: gen/out}}
  dd: {kind: basic.decimator, params: {type: vector3, factor: 0}, inputs: {in: d/out}}
  g: {kind: basic.gian, inputs: {inn: gen/outt}}
