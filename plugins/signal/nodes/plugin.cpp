// The signal plugin: accelerometer conditioning and camera delay estimation (issue 5,
// thesis chapters 3.1, 4.1, 5.1.3, Appendix D.5-D.9). See docs/signal.md.
#include "kinds.hpp"

namespace {
const tipcast::KindDescriptor kKinds[] = {
    tipcast::signal::accel_calibration_kind(), tipcast::signal::lowpass_kind(),
    tipcast::signal::moving_average_kind(),    tipcast::signal::savitzky_golay_kind(),
    tipcast::signal::lowess_kind(),            tipcast::signal::walking_bias_kind(),
    tipcast::signal::integrator_kind(),        tipcast::signal::displacement_kind(),
    tipcast::signal::xcorr_delay_kind(),       tipcast::signal::axis_kind(),
};
}  // namespace

TIPCAST_PLUGIN("signal", "0.1.0", kKinds)
