// The devices plugin: the real rig's hardware through the same ports as the simulated rig
// (issue 8), so a pipeline moves from simulation to hardware by changing its sources.
#include "tipcast/sdk/plugin.hpp"

namespace tipcast::devices {
KindDescriptor arduino_motor_kind();  // arduino_motor_node.cpp
KindDescriptor serial_adc_kind();     // serial_adc_node.cpp
KindDescriptor camera_kind();         // camera_node.cpp
}  // namespace tipcast::devices

namespace {
const tipcast::KindDescriptor kKinds[] = {
    tipcast::devices::arduino_motor_kind(),
    tipcast::devices::serial_adc_kind(),
    tipcast::devices::camera_kind(),
};
}  // namespace

TIPCAST_PLUGIN("devices", "0.1.0", kKinds)
