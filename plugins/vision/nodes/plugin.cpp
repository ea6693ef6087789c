// The vision plugin: the tip-LED tracker and the ceiling-marker localiser (OpenCV).
#include "kinds.hpp"

namespace {
const tipcast::KindDescriptor kKinds[] = {
    tipcast::vision::led_tracker_kind(),
    tipcast::vision::ceiling_marker_kind(),
};
}  // namespace

TIPCAST_PLUGIN("vision", "0.1.0", kKinds)
