// The fusion plugin: the thesis's Kalman filters (chapter 5).
#include "tipcast/sdk/plugin.hpp"

namespace tipcast::fusion {
KindDescriptor ekf_kind();
KindDescriptor kf_kind();
}  // namespace tipcast::fusion

namespace {
const tipcast::KindDescriptor kKinds[] = {tipcast::fusion::ekf_kind(), tipcast::fusion::kf_kind()};
}  // namespace

TIPCAST_PLUGIN("fusion", "0.1.0", kKinds)
