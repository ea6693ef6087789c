// The node kinds of the basic plugin, one per file.
#pragma once

#include "tipcast/sdk/plugin.hpp"

namespace tipcast::basic {

KindDescriptor signal_generator_kind();
KindDescriptor gain_kind();
KindDescriptor delay_kind();
KindDescriptor decimator_kind();
KindDescriptor probe_kind();

/// The message types a type-generic node (delay, decimator) can be set to carry.
inline std::vector<std::string> carried_type_names() {
  return {"scalar", "vector3", "count", "image", "truth", "estimate", "prediction", "event"};
}

}  // namespace tipcast::basic
