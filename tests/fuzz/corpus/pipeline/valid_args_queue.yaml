#set gen.amplitude=2.5
#set args.rate=500
name: fuzz_seed
clock: fast
duration: 2
seed: 7
args: {rate: 1000, gain: 0.5, label: "x"}
record: {topics: [gen/out, g/out]}
server: {listen: "127.0.0.1:0", topics: ["${label}"]}
nodes:
  gen:
    kind: basic.signal
    params: {shape: chirp, amplitude: 1.0, frequency: 1, frequency_end: 20, rate: "${rate}"}
  g:
    kind: basic.gain
    params: {gain: "${gain}", offset: "-${gain}"}
    inputs: {in: {from: gen/out, queue: {size: 4, policy: drop_oldest}}}
    on_error: skip
  dec:
    kind: basic.decimator
    params: {factor: 10}
    inputs: {in: g/out}
  probe:
    kind: basic.probe
    params: {min: -10, max: 10, min_count: 1}
    inputs: {in: dec/out}
