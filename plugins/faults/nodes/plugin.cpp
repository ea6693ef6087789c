// The faults plugin: sensor faults injected on purpose, for the fault-injection scenarios
// of pipelines/faults/ (issue 9).
#include "kinds.hpp"

namespace {
const tipcast::KindDescriptor kKinds[] = {
    tipcast::faults::camera_kind(),
    tipcast::faults::accel_kind(),
};
}  // namespace

TIPCAST_PLUGIN("faults", "0.1.0", kKinds)
