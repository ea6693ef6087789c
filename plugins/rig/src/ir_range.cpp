#include "tipcast/rig/ir_range.hpp"

#include <algorithm>
#include <stdexcept>

namespace tipcast::rig {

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
