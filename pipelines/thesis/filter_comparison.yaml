# The four smoothing filters of thesis section 4.1 (Table 4.1, Figs. 4.2-4.4): low-pass,
# moving average, Savitzky-Golay and Lowess on the tip accelerometer's x axis at 11 kHz.
#
# Static (Table 4.1): `track` (rig.linear_track, never moving) is the accelerometer at rest;
# `static_*` filter its x axis and `eval_static_*` score them against the true 0 m/s^2, so
# rmse_m is the filtered signal's standard deviation about the truth (m/s^2 here, not m) and
# max_abs_m its largest error (half the thesis's "range" for a centred error); the node's
# mean_ns in the summary is the processing time per sample (the thesis gives MATLAB's time
# for a batch).
# Vibration (section 4.1.2): `rig` (rig.mflm, the default 2.68 V step) shakes the beam;
# `lag_*` (signal.xcorr_delay, time_base t) cross-correlate each filter's output with the raw
# signal and publish the filter's lag (the thesis: moving average about 2 ms, low-pass 1 ms).
# Filters as the thesis ran them: 50-point windows, MATLAB smooth()'s centred moving average,
# Savitzky-Golay (order 2) and Lowess (stamped at the window's centre, so their delay is in the
# stamps and the lag is ~0), the causal low-pass of D.8 (22 Hz at 11 kHz).
#   tipcast run pipelines/thesis/filter_comparison.yaml --summary-json out.json --record rec/
# (docs/results/filter_comparison.md has the table and the command regenerating it.)
name: filter_comparison
clock: fast
duration: 6
seed: ${seed}
args:
  seed: 1
  window: 50
nodes:
  track:
    kind: rig.linear_track
    params: {start: 1000}
  cal:
    kind: signal.accel_calibration
    inputs: {raw: track/accel}
  raw:
    kind: signal.axis
    params: {axis: x}
    inputs: {in: cal/accel}
  static_lowpass:
    kind: signal.lowpass
    params: {order: 2, cutoff: 22}
    inputs: {in: raw/out}
  static_moving_average:
    kind: signal.moving_average
    params: {window: "${window}", point: centred}
    inputs: {in: raw/out}
  static_savitzky_golay:
    kind: signal.savitzky_golay
    params: {window: "${window}", order: 2, point: centred}
    inputs: {in: raw/out}
  static_lowess:
    kind: signal.lowess
    params: {window: "${window}", point: centred}
    inputs: {in: raw/out}
  eval_static_raw:
    kind: eval.score
    params: {field: base_a}
    inputs: {value: raw/out, reference: track/truth}
  eval_static_lowpass:
    kind: eval.score
    params: {field: base_a, warmup: 0.1}
    inputs: {value: static_lowpass/out, reference: track/truth}
  eval_static_moving_average:
    kind: eval.score
    params: {field: base_a, warmup: 0.1}
    inputs: {value: static_moving_average/out, reference: track/truth}
  eval_static_savitzky_golay:
    kind: eval.score
    params: {field: base_a, warmup: 0.1}
    inputs: {value: static_savitzky_golay/out, reference: track/truth}
  eval_static_lowess:
    kind: eval.score
    params: {field: base_a, warmup: 0.1}
    inputs: {value: static_lowess/out, reference: track/truth}
  rig:
    kind: rig.mflm
    params: {camera_fps_min: 1, camera_fps_max: 1, webcam_fps: 0.1}
  rig_cal:
    kind: signal.accel_calibration
    inputs: {raw: rig/accel}
  vib_raw:
    kind: signal.axis
    params: {axis: x}
    inputs: {in: rig_cal/accel}
  vib_lowpass:
    kind: signal.lowpass
    params: {order: 2, cutoff: 22}
    inputs: {in: vib_raw/out}
  vib_moving_average:
    kind: signal.moving_average
    params: {window: "${window}", point: centred}
    inputs: {in: vib_raw/out}
  vib_savitzky_golay:
    kind: signal.savitzky_golay
    params: {window: "${window}", order: 2, point: centred}
    inputs: {in: vib_raw/out}
  vib_lowess:
    kind: signal.lowess
    params: {window: "${window}", point: centred}
    inputs: {in: vib_raw/out}
  dec_lowpass:
    kind: basic.decimator
    params: {factor: 11}
    inputs: {in: vib_lowpass/out}
  lag_lowpass:
    kind: signal.xcorr_delay
    params: {time_base: t, min_delay: -0.01, max_delay: 0.03, resolution: 0.0001, window: 4, detrend: 0.3, min_samples: 1000, initial_delay: 0}
    inputs: {reference: vib_raw/out, delayed: dec_lowpass/out}
  dec_moving_average:
    kind: basic.decimator
    params: {factor: 11}
    inputs: {in: vib_moving_average/out}
  lag_moving_average:
    kind: signal.xcorr_delay
    params: {time_base: t, min_delay: -0.01, max_delay: 0.03, resolution: 0.0001, window: 4, detrend: 0.3, min_samples: 1000, initial_delay: 0}
    inputs: {reference: vib_raw/out, delayed: dec_moving_average/out}
  dec_savitzky_golay:
    kind: basic.decimator
    params: {factor: 11}
    inputs: {in: vib_savitzky_golay/out}
  lag_savitzky_golay:
    kind: signal.xcorr_delay
    params: {time_base: t, min_delay: -0.01, max_delay: 0.03, resolution: 0.0001, window: 4, detrend: 0.3, min_samples: 1000, initial_delay: 0}
    inputs: {reference: vib_raw/out, delayed: dec_savitzky_golay/out}
  dec_lowess:
    kind: basic.decimator
    params: {factor: 11}
    inputs: {in: vib_lowess/out}
  lag_lowess:
    kind: signal.xcorr_delay
    params: {time_base: t, min_delay: -0.01, max_delay: 0.03, resolution: 0.0001, window: 4, detrend: 0.3, min_samples: 1000, initial_delay: 0}
    inputs: {reference: vib_raw/out, delayed: dec_lowess/out}
record: {topics: [lag_lowpass/delay, lag_moving_average/delay, lag_savitzky_golay/delay, lag_lowess/delay]}
