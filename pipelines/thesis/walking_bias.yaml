# Walking bias (thesis sections 3.1.6 and 4.1.4, Figs. 4.6-4.9, Appendix D.9): the tip
# accelerometer held still for 14 s, its acceleration double-integrated with and without the
# walking-bias remover, on x at zero acceleration and on z at a constant 1 g (9.81 m/s^2 taken
# off before integrating, so what integrates is the error). The thesis reports 1.079 m (zero)
# and 2.7 m (1 g) of displacement error after 14 s without the remover, 0 and 0.1 m with it
# (100 % and 90 % improvement).
#
# `track` (rig.linear_track, start beyond the run: it never moves) publishes the MMA7260Q's
# raw voltages at 11 kHz with its walking bias; `cal` applies eq. 3.1, `lp` the low-pass D.5
# applies before sortout (D.8's design, 22 Hz at the real 11 kHz), `wb` D.9's remover. Each
# `disp_*` double-integrates one axis (D.7 without the platform and the mean removal: the
# drift itself is the result); `eval_*` score it against the truth (no motion: tip_w = 0),
# so max_abs_m is the largest displacement error over the 14 s and rmse_m its RMS:
#   tipcast run pipelines/thesis/walking_bias.yaml --summary-json out.json
# At 1 g, D.9's constant branch replaces a quiet window by its mean, which holds the walking
# bias: a mean keeps the slow part of the signal, the part that integrates to drift, so
# eval_const_removed is no better than eval_const_raw whatever the bias's correlation time.
# The thesis's 90 % (Fig. 4.9) is what the remover does when the 1 g is taken off before it
# (`g_off`: z - 9.81, then its zero branch applies, as at zero acceleration): eval_const_g_off.
# (docs/results/walking_bias.md: the figures and the runs behind this reading.)
# (docs/results/walking_bias.md has the table and the command regenerating it.)
name: walking_bias
clock: fast
duration: 14
seed: ${seed}
args:
  seed: 1
nodes:
  track:
    kind: rig.linear_track
    params: {start: 1000}
  cal:
    kind: signal.accel_calibration
    inputs: {raw: track/accel}
  lp:
    kind: signal.lowpass
    params: {type: vector3, order: 2, cutoff: 22}
    inputs: {in: cal/accel}
  wb:
    kind: signal.walking_bias
    params: {type: vector3, window: 500, step: 25, std_threshold: 0.045, mean_threshold: 1.0}
    inputs: {in: lp/out}
  disp_zero_raw:
    kind: signal.displacement
    params: {axis: x, mean_window: 0}
    inputs: {accel: lp/out}
  disp_zero_removed:
    kind: signal.displacement
    params: {axis: x, mean_window: 0}
    inputs: {accel: wb/out}
  disp_const_raw:
    kind: signal.displacement
    params: {axis: z, subtract: 9.81, mean_window: 0}
    inputs: {accel: lp/out}
  disp_const_removed:
    kind: signal.displacement
    params: {axis: z, subtract: 9.81, mean_window: 0}
    inputs: {accel: wb/out}
  eval_zero_raw:
    kind: eval.score
    inputs: {value: disp_zero_raw/displacement, reference: track/truth}
  eval_zero_removed:
    kind: eval.score
    inputs: {value: disp_zero_removed/displacement, reference: track/truth}
  eval_const_raw:
    kind: eval.score
    inputs: {value: disp_const_raw/displacement, reference: track/truth}
  eval_const_removed:
    kind: eval.score
    inputs: {value: disp_const_removed/displacement, reference: track/truth}
  g_off:
    kind: signal.axis
    params: {axis: z, offset: -9.81}
    inputs: {in: lp/out}
  wb_g_off:
    kind: signal.walking_bias
    params: {window: 500, step: 25, std_threshold: 0.045, mean_threshold: 1.0}
    inputs: {in: g_off/out}
  vel_const_g_off:
    kind: signal.integrator
    inputs: {in: wb_g_off/out}
  disp_const_g_off:
    kind: signal.integrator
    inputs: {in: vel_const_g_off/out}
  eval_const_g_off:
    kind: eval.score
    inputs: {value: disp_const_g_off/out, reference: track/truth}
record: {topics: [disp_zero_raw/displacement, disp_zero_removed/displacement, disp_const_raw/displacement, disp_const_removed/displacement, disp_const_g_off/out]}
