// The node kinds of the faults plugin, one per file.
#pragma once

#include <cstdint>

#include "tipcast/sdk/plugin.hpp"

namespace tipcast::faults {

KindDescriptor camera_kind();
KindDescriptor accel_kind();

/// A uniform number in [0, 1) from a 64-bit generator: the top 53 bits, so the draws are
/// the same on every standard library (std::uniform_real_distribution is not).
template <class Gen>
double uniform01(Gen& gen) {
  return static_cast<double>(gen() >> 11) * 0x1.0p-53;
}

}  // namespace tipcast::faults
