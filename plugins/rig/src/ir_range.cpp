#include "tipcast/rig/ir_range.hpp"

#include <algorithm>
#include <stdexcept>

namespace tipcast::rig {

void IrRangeParams::describe(FieldList<IrRangeParams>& f) {
  using P = IrRangeParams;
  f.field(&P::rate, "ir_rate", "IR sensor sample rate (the thesis: 25 kHz)").unit("Hz").range(1, 25000);
  f.field(&P::curve_a, "ir_curve_a", "IR curve V = a / (d + b): a").unit("V m").range(1e-6, 100);
  f.field(&P::curve_b, "ir_curve_b", "IR curve V = a / (d + b): b").unit("m").range(-0.09, 10);
  f.field(&P::standoff, "ir_standoff", "IR sensor to tip distance at rest (sensor on the base, ahead of the tip)")
      .unit("m")
      .range(0, 10);
  f.field(&P::d_min, "ir_d_min", "IR sensor range: shortest distance (clamped below)").unit("m").range(0, 10);
  f.field(&P::d_max, "ir_d_max", "IR sensor range: longest distance (clamped above)").unit("m").range(0, 10);
  f.field(&P::noise, "ir_noise", "IR output noise standard deviation").unit("V").range(0, 10);
}

std::optional<FieldProblem> IrRangeParams::validate() const {
  if (!(d_max > d_min)) return FieldProblem{"ir_d_max", "must exceed ir_d_min"};
  if (!(d_min + curve_b > 0)) return FieldProblem{"ir_curve_b", "must make ir_d_min + ir_curve_b positive"};
  return std::nullopt;
}

IrRangeParams long_range_ir_defaults() {
  IrRangeParams p;
  p.rate = 60.0;  // the datasheet's 16.5 ms measuring period
  p.curve_a = 1.344;
  p.curve_b = 0.0;
  p.offset = 1.156;
  p.d_min = 1.0;
  p.d_max = 5.5;
  p.noise = 0.01;
  return p;
}

IrRangeSensor::IrRangeSensor(const IrRangeParams& p, std::uint64_t seed, std::uint64_t tag)
    : p_(p), noise_(sensor_seed(seed, tag)) {
  if (!(p_.curve_a > 0) || !(p_.d_min + p_.curve_b > 0) || !(p_.d_max > p_.d_min))
    throw std::invalid_argument("ir sensor: needs curve_a > 0, d_min + curve_b > 0 and d_max > d_min");
}

double IrRangeSensor::voltage(double d) const {
  return p_.curve_a / (std::clamp(d, p_.d_min, p_.d_max) + p_.curve_b) + p_.offset;
}

double IrRangeSensor::distance_from_voltage(double v) const { return p_.curve_a / (v - p_.offset) - p_.curve_b; }

double IrRangeSensor::sample_distance(double d) { return voltage(d) + p_.noise * noise_(); }

}  // namespace tipcast::rig
