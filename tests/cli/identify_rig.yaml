# The recording `tipcast identify rig` is tested on (tests/cli/identify_rig_test.cpp): the
# simulated rig alone, driven forward and backward at two levels each with rests between
# (the dead band and the gain need two levels a way, the bias needs rests), 20 s.
#   tipcast run tests/cli/identify_rig.yaml --record REC [--set rig.payload=0.03 ...]
#   tipcast identify rig REC --out preset.yaml
name: identify_rig
clock: fast
duration: 20
seed: ${seed}
args:
  seed: 1
nodes:
  rig:
    kind: rig.mflm
    params:
      voltage_profile: [1.0, 2.0, 3.5, 0.0, 5.0, -2.5, 7.5, 0.0, 9.0, 3.2, 11.5, 0.0, 13.0, -1.6, 16.0, 0.0]
      # A drag growing with the distance travelled is outside the identified model (a constant
      # Coulomb friction): with the default 0.4 N/m the dead bands come out 0.05 and 0.14 V high.
      cable_drag: 0
record:
  topics: [rig/voltage, rig/encoder, rig/camera, rig/accel, rig/truth]
