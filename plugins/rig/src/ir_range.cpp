#include "tipcast/rig/ir_range.hpp"

#include <algorithm>
#include <stdexcept>

namespace tipcast::rig {

IrRangeSensor::IrRangeSensor(const IrRangeParams& p, std::uint64_t seed) : p_(p), noise_(sensor_seed(seed, 3)) {
  if (!(p_.curve_a > 0) || !(p_.d_min + p_.curve_b > 0) || !(p_.d_max > p_.d_min))
    throw std::invalid_argument("ir sensor: needs curve_a > 0, d_min + curve_b > 0 and d_max > d_min");
}

double IrRangeSensor::voltage(double d) const { return p_.curve_a / (std::clamp(d, p_.d_min, p_.d_max) + p_.curve_b); }

double IrRangeSensor::distance_from_voltage(double v) const { return p_.curve_a / v - p_.curve_b; }

double IrRangeSensor::sample(const RigTruth& s) { return voltage(distance(s)) + p_.noise * noise_(); }

}  // namespace tipcast::rig
