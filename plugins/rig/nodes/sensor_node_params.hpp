// What the rig kinds (rig.mflm, rig.beam_bench, rig.linear_track) share beside the sensors'
// own described structs (AccelerometerParams, IrRangeParams, LedCameraParams, WebcamParams
// in the rig library's headers, declared by the nodes with spec.params): the truth
// stream's rate, rig.mflm's long-range IR sensor, and CameraDriver, which runs a LedCamera
// inside a source node: it samples the tip at the exposure's blur instants and publishes
// each frame at its last one, delivered at t_avail.
#pragma once

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/rig/ir_range.hpp"
#include "tipcast/rig/led_camera.hpp"
#include "tipcast/rig/webcam.hpp"

namespace tipcast::rig {

/// The truth stream's rate, the same parameter on every rig kind.
struct TruthStreamParams {
  double truth_rate = 2000.0;  ///< Hz

  static void describe(FieldList<TruthStreamParams>& f) {
    f.field(&TruthStreamParams::truth_rate, "truth_rate", "truth sample rate").unit("Hz").range(1, 1e6);
  }
};

/// rig.mflm's long-range GP2Y0A710K0F on the platform, looking at a wall ahead: its rate
/// and noise are parameters (the rest of the sensor is long_range_ir_defaults()), and the
/// wall's distance at the start.
struct LongRangeIrParams {
  IrRangeParams sensor = long_range_ir_defaults();
  double wall = 4.0;  ///< m

  static void describe(FieldList<LongRangeIrParams>& f) {
    using P = LongRangeIrParams;
    f.field(&P::sensor, &IrRangeParams::rate, "ir_platform_rate", "long-range IR sample rate (16.5 ms measuring period)")
        .unit("Hz")
        .range(1, 1000);
    f.field(&P::wall, "ir_platform_wall", "distance from the long-range IR sensor to the wall ahead at the start")
        .unit("m")
        .range(0, 100);
    f.field(&P::sensor, &IrRangeParams::noise, "ir_platform_noise", "long-range IR output noise standard deviation")
        .unit("V")
        .range(0, 10);
  }
};

/// Runs a LedCamera in a source node that wakes at every instant step() returns.
class CameraDriver {
 public:
  void start(const LedCameraParams& p, std::uint64_t seed) {
    camera_.emplace(p, seed);
    blur_w_.clear();
  }
  bool started() const { return camera_.has_value(); }
  /// Next instant the camera needs the tip deflection at.
  Time next() const { return camera_->next().blur_times[blur_w_.size()]; }
  /// At `now` with tip deflection `w`: samples it if it is a blur instant, and at the
  /// frame's last one renders and publishes it (t mid-exposure, delivered at t_avail).
  void step(Context& ctx, OutputPort out, Time now, double w) {
    const CameraFrameTiming& f = camera_->next();
    if (f.blur_times[blur_w_.size()] != now) return;
    blur_w_.push_back(w);
    if (blur_w_.size() < f.blur_times.size()) return;
    if (!f.dropped) ctx.publish(out, f.mid, make_image(camera_->render(blur_w_)), f.available);
    blur_w_.clear();
    camera_->advance();
  }

 private:
  std::optional<LedCamera> camera_;
  std::vector<double> blur_w_;
};

}  // namespace tipcast::rig
