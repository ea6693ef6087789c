# The beam bench (issue 4; thesis section 5.5, results 6.1): the beam clamped to a fixed
# base, released at t = 0 from tip deflection args.deflection (the thesis: 0.04, 0.05,
# 0.08, 0.10 m) with args.payload at the tip (0 to 0.06 kg), ringing down freely.
# `bench` (rig.beam_bench) publishes bench/truth (exact tip deflection, 2 kHz),
# bench/ir_tip (the Sharp IR sensor's voltage) and bench/camera (tip-LED frames).
# Record them with:
#   tipcast run pipelines/thesis/beam_bench.yaml --set args.payload=0.03 --record out/
name: beam_bench
clock: fast
duration: 10
seed: ${seed}
args:
  payload: 0.0
  deflection: 0.08
  seed: 1
nodes:
  bench:
    kind: rig.beam_bench
    params:
      payload: ${payload}
      initial_deflection: ${deflection}
