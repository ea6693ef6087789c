// The basic plugin: general-purpose nodes for building and testing pipelines.
#include "kinds.hpp"

namespace {
const tipcast::KindDescriptor kKinds[] = {
    tipcast::basic::signal_generator_kind(), tipcast::basic::gain_kind(),  tipcast::basic::delay_kind(),
    tipcast::basic::decimator_kind(),        tipcast::basic::probe_kind(),
};
}  // namespace

TIPCAST_PLUGIN("basic", "0.1.0", kKinds)
