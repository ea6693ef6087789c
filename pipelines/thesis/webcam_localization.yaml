# Platform localisation with the upward webcam (issue 5; thesis sections 3.2.5, 4.2.1-4.2.3):
# rig.mflm drives at a constant speed set by args.voltage (about 0.0485 m/s per volt above
# 0.53 V: 1.35 V ~ 0.04 m/s, 4.65 V ~ 0.2, 6.7 V ~ 0.3, 8.8 V ~ 0.4, 12.9 V ~ 0.6, 17 V ~
# 0.8 m/s) under the ceiling marker, which stays in view for the first 1.39 m.
#
#   marker_gain    eq. 3.11's pixel gain alone (section 4.2.1: up to 28 mm off at 1.2 m)
#   marker_table   the table taught every 50 mm (section 4.2.2), below
#   marker_strict  the table, with the thesis's strictness in area matching (area within 80 %
#                  of the still marker's, nearly square): loses the blurred marker from about
#                  0.4-0.5 m/s as section 4.2.3 reports
#   eval_*         each position against the platform's true position (truth base_d); n is the
#                  number of frames with a fix (30 per second while the marker is in view)
#
# The table was taught on the simulated webcam with the platform still every 50 mm from
# -1.35 m (regenerate: build/bin/tipcast_teach_marker_table; the static tests of sections
# 4.2.1-4.2.2: build/bin/tipcast_teach_marker_table --static-test).
#   tipcast sweep pipelines/thesis/webcam_localization.yaml --grid args.voltage=1.35,4.65,6.7,8.8,12.9,17 --out results/webcam
name: webcam_localization
clock: fast
duration: 8
seed: ${seed}
args:
  voltage: 4.65
  payload: 0.0
  seed: 1
  horizon: 0.15
  step_start: 0.5
  step_duration: 20
nodes:
  rig:
    kind: rig.mflm
    params:
      voltage: ${voltage}
      payload: ${payload}
      step_start: ${step_start}
      step_duration: ${step_duration}
  marker_gain:
    kind: vision.ceiling_marker
    inputs: {image: rig/webcam}
  marker_table:
    kind: vision.ceiling_marker
    params:
      table_start: -1.35
      table_step: 0.05
      table_columns: [622.164, 611.514, 601.015, 590.376, 579.398, 568.564, 557.601, 546.573, 535.574, 524.519, 513.514, 502.271, 491.077, 479.873, 468.644, 457.288, 445.933, 434.494, 423.093, 411.661, 400.065, 388.675, 377.057, 365.634, 354.081, 342.698, 331.081, 319.468, 307.950, 296.325, 284.954, 273.377, 261.971, 250.327, 238.925, 227.348, 215.918, 204.492, 193.064, 181.705, 170.315, 159.119, 147.898, 136.694, 125.519, 114.435, 103.435, 92.409, 81.458, 70.444, 59.536, 48.657, 37.972, 27.534, 16.854]
    inputs: {image: rig/webcam}
  marker_strict:
    kind: vision.ceiling_marker
    params:
      table_start: -1.35
      table_step: 0.05
      table_columns: [622.164, 611.514, 601.015, 590.376, 579.398, 568.564, 557.601, 546.573, 535.574, 524.519, 513.514, 502.271, 491.077, 479.873, 468.644, 457.288, 445.933, 434.494, 423.093, 411.661, 400.065, 388.675, 377.057, 365.634, 354.081, 342.698, 331.081, 319.468, 307.950, 296.325, 284.954, 273.377, 261.971, 250.327, 238.925, 227.348, 215.918, 204.492, 193.064, 181.705, 170.315, 159.119, 147.898, 136.694, 125.519, 114.435, 103.435, 92.409, 81.458, 70.444, 59.536, 48.657, 37.972, 27.534, 16.854]
      min_area_ratio: 0.8
      max_aspect: 1.25
    inputs: {image: rig/webcam}
  eval_gain:
    kind: eval.score
    params: {field: base_d}
    inputs: {value: marker_gain/position, reference: rig/truth}
  eval_table:
    kind: eval.score
    params: {field: base_d}
    inputs: {value: marker_table/position, reference: rig/truth}
  eval_strict:
    kind: eval.score
    params: {field: base_d}
    inputs: {value: marker_strict/position, reference: rig/truth}
record: {topics: [rig/truth, marker_gain/position, marker_table/position, marker_strict/position]}
