// The predict plugin: the thesis's predictors (section 5.3, Appendix D.13-D.15).
#include "tipcast/sdk/plugin.hpp"

namespace tipcast::predict {
KindDescriptor model_based_kind();
KindDescriptor ekf_model_based_kind();
KindDescriptor modal_kind();
}  // namespace tipcast::predict

namespace {
const tipcast::KindDescriptor kKinds[] = {tipcast::predict::model_based_kind(), tipcast::predict::ekf_model_based_kind(),
                                       tipcast::predict::modal_kind()};
}  // namespace

TIPCAST_PLUGIN("predict", "0.1.0", kKinds)
