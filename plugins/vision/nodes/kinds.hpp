// The node kinds of the vision plugin, one per file.
#pragma once

#include "tipcast/sdk/plugin.hpp"

namespace tipcast::vision {

KindDescriptor led_tracker_kind();
KindDescriptor ceiling_marker_kind();

}  // namespace tipcast::vision
