// The short-range IR distance sensor at the tip: a Sharp GP2Y0A21YK (thesis section 5.7.1,
// the reference the thesis measured the tip vibration with), output voltage.
//
// Mounting: on the platform, at the tip's height, `standoff` metres ahead of the tip at
// rest and looking back at it, so it moves with the base and the distance is
//   d = standoff + w           (w: the tip's lag, truth tip_w)
// Curve: the datasheet's voltage-distance curve over its 10-80 cm range, V = a / (d + b)
// (a = 0.307 V m, b = 0.0333 m fit the typical curve: 2.30 V at 10 cm, 1.32 V at 20 cm,
// 0.92 V at 30 cm, 0.37 V at 80 cm). Outside [d_min, d_max] the distance is clamped (the
// real part folds back below about 7 cm, not modelled). Noise: white, Gaussian, in volts.
//
// Standoff (default 0.20 m): the middle of the distances the tip sweeps in the step tests
// (up to about +-8 cm, so d stays within the 10-80 cm range). The curve is linear only near
// its working point: over +-2 cm (the "about 4 cm" of section 5.7.1) it departs from its
// tangent at 20 cm by about 10 % of the swing, over +-8 cm by 25 to 50 %: read it with
// distance_from_voltage, not a linear scale.
//
// The same class models the long-range GP2Y0A710K0F on the platform (Appendix B.3.1,
// 100-550 cm), looking ahead at a wall: d = wall - base_d, and its curve is linear in 1/d
// with an offset, V = a / d + c (a = 1.344 V m, c = 1.156 V: 2.5 V at 1 m, 1.4 V at 5.5 m,
// the datasheet's typical curve), so `offset` is c and curve_b 0.
#pragma once

#include <cstdint>
#include <optional>

#include "tipcast/rig/mflm_rig.hpp"
#include "tipcast/rig/sensor_random.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::rig {

/// The IR sensor's options; described under the tip sensor's `ir_*` names (the long-range
/// sensor's node parameters are fields of its own struct, rig nodes' sensor_node_params.hpp).
struct IrRangeParams {
  double rate = 2500.0;     ///< Hz (the thesis acquired it at 25 kHz)
  double curve_a = 0.307;   ///< V m
  double curve_b = 0.0333;  ///< m
  double standoff = 0.20;   ///< m, sensor to tip at rest
  double d_min = 0.10;      ///< m, datasheet range
  double d_max = 0.80;      ///< m
  double noise = 0.005;     ///< V, standard deviation of the output noise
  double offset = 0.0;      ///< V added to the curve (the long-range sensor's c; not described)

  static void describe(FieldList<IrRangeParams>& f);
  /// The clamp range is not empty (d_max > d_min) and the curve is finite on it (d_min + curve_b > 0).
  std::optional<FieldProblem> validate() const;
};

/// The long-range GP2Y0A710K0F's defaults (standoff unused: the node gives the distance).
IrRangeParams long_range_ir_defaults();

class IrRangeSensor {
 public:
  /// `tag` names the sensor's own noise stream (sensor_random.hpp): 3 the tip sensor.
  IrRangeSensor(const IrRangeParams& p, std::uint64_t seed, std::uint64_t tag = 3);

  /// Noise-free output voltage at distance d (m).
  double voltage(double d) const;
  /// The curve inverted: distance (m) for an output voltage.
  double distance_from_voltage(double v) const;
  /// Distance (m) from the sensor to the tip for the truth.
  double distance(const RigTruth& s) const { return p_.standoff + s.tip_w; }
  /// Next sample: the noisy output voltage for the truth at its time.
  double sample(const RigTruth& s) { return sample_distance(distance(s)); }
  /// Next sample at distance d (m).
  double sample_distance(double d);

  const IrRangeParams& params() const { return p_; }

 private:
  IrRangeParams p_;
  Gaussian noise_;
};

}  // namespace tipcast::rig
