# The accelerometer on a linear track (issue 4; thesis section 3.1.7, the KUKA robot):
# carried 0.8 m along x at args.speed (0.05 to 2 m/s; 2 m/s^2 at the ends, so above about
# 1.26 m/s raise track.acceleration to speed^2 / 0.8), starting at 1 s.
# `track` (rig.linear_track) publishes track/accel (the MMA7260Q's raw x, y, z voltages,
# 11 kHz) and track/truth (the carriage's position, velocity, acceleration as base_d,
# base_v, base_a: the reference position). Record them with:
#   tipcast run pipelines/thesis/linear_track.yaml --set args.speed=0.5 --record out/
# The run lasts 20 s so that the slowest speed (16 s on the path) finishes.
name: linear_track
clock: fast
duration: 20
seed: ${seed}
args:
  speed: 0.25
  seed: 1
nodes:
  track:
    kind: rig.linear_track
    params:
      speed: ${speed}
