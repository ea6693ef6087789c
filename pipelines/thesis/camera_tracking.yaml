# LED tracking on the beam bench (issue 5; thesis sections 3.2.6, 4.2.4-4.2.5): the beam,
# clamped, is released from args.deflection (section 3.2.6 II: 4 cm) and rings down; the CMOS
# camera at its root films the tip LED (57-60 fps, 16 ms exposure, ~0.097 s lag) and
# vision.led_tracker turns each frame into the tip deflection.
#
#   eval_led    the tracker's deflection at the frame's capture time (mid-exposure) against
#               the true tip deflection: the camera's accuracy (section 4.2.5)
#   eval_held   the same measurements taken as true when they arrive (shifted by the mean lag
#               args.lag, as the thesis's Fig. 4.35 plots them): the error the camera's lag
#               causes without timestamp exchange
#
# Run it, or sweep it as docs/results/vision_odometry.md does:
#   tipcast run pipelines/thesis/camera_tracking.yaml --summary-json out.json
#   tipcast sweep pipelines/thesis/camera_tracking.yaml --grid args.deflection=0.04,0.08,0.10 --out results/camera
name: camera_tracking
clock: fast
duration: 10
seed: ${seed}
args:
  deflection: 0.04
  payload: 0.0
  lag: 0.097
  seed: 1
nodes:
  bench:
    kind: rig.beam_bench
    params:
      payload: ${payload}
      initial_deflection: ${deflection}
  led:
    kind: vision.led_tracker
    inputs: {image: bench/camera}
  eval_led:
    kind: eval.score
    inputs: {value: led/deflection, reference: bench/truth}
  held:
    kind: basic.delay
    params: {delay: "${lag}", retime: true}
    inputs: {in: led/deflection}
  eval_held:
    kind: eval.score
    inputs: {value: held/out, reference: bench/truth}
record: {topics: [bench/truth, led/deflection, led/found, held/out]}
