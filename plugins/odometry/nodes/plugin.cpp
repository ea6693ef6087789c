// The odometry plugin: wheel odometry from the driving wheel's encoder.
#include "kinds.hpp"

namespace {
const tipcast::KindDescriptor kKinds[] = {
    tipcast::odometry::encoder_kind(),
    tipcast::odometry::quadrature_kind(),
};
}  // namespace

TIPCAST_PLUGIN("odometry", "0.1.0", kKinds)
