// The node kinds of the odometry plugin, one per file.
#pragma once

#include "tipcast/sdk/plugin.hpp"

namespace tipcast::odometry {

KindDescriptor encoder_kind();
KindDescriptor quadrature_kind();

}  // namespace tipcast::odometry
