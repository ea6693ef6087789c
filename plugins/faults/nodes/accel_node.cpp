// faults.accel: spoils an accelerometer stream (vector3) on purpose: saturation, a burst of
// NaN samples, a stuck axis, a change of sample rate, timestamps that go backwards.
//
//   in (vector3) --> [faults.accel] --> out (vector3)  the same samples, spoiled
//
// Put it after signal.accel_calibration, so `limit` is in m/s^2 (before it, in volts).
// What happens to a sample captured at `t`, in this order:
//
//   rate change   t >= decimate_from (when decimate > 1): only every decimate-th sample is
//                 passed on (11 kHz becomes 11/decimate kHz); the others are counted in
//                 `dropped`.
//   backwards     the first backwards_count samples with t >= backwards_at are published
//                 with t - backwards_step (earlier than samples already published).
//   stuck axis    stuck_start <= t < stuck_start + stuck_duration: axis `stuck_axis`
//                 repeats the value it had in the last sample before.
//   saturation    the axes of `limit_axes` clipped to [-limit, +limit] (limit 0: none; z
//                 carries gravity, 9.8 m/s^2, so a low limit is for x and y).
//   NaN burst     the first nan_count samples with t >= nan_start get NaN on all axes. The
//                 runtime refuses to publish them (counted as the node's `rejected_nonfinite`
//                 and `dropped`), so what the burst does downstream is a gap of nan_count
//                 samples.
//
// Each fault publishes an event when it first acts and, for the burst, the stuck spell and
// the backwards run, one when it is over; every `report_interval` s, when something
// changed, an event gives the counts so far: samples, decimated, backwards, stuck, clipped,
// NaN. Decimated samples are also the node's `dropped` in the run summary, NaN ones its
// `rejected_nonfinite` (and `dropped`). No draw is random, so the
// seed does not matter: a run is the same every time.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "kinds.hpp"
#include "tipcast/sdk/node.hpp"

namespace tipcast::faults {

namespace {

struct AccelFaultParams {
  double limit = 0.0;
  std::string limit_axes = "xyz";
  double nan_start = 0.0;
  std::int64_t nan_count = std::int64_t{0};
  std::string stuck_axis = "none";
  double stuck_start = 0.0;
  double stuck_duration = 0.0;
  std::int64_t decimate = std::int64_t{1};
  double decimate_from = 0.0;
  double backwards_at = 0.0;
  std::int64_t backwards_count = std::int64_t{0};
  double backwards_step = 0.001;
  double report_interval = 5.0;

  static void describe(FieldList<AccelFaultParams>& f) {
    using P = AccelFaultParams;
    f.field(&P::limit, "limit", "saturation: the axes of limit_axes clipped to +-limit (0: none)").range(0, 1e9);
    f.field(&P::limit_axes, "limit_axes", "the axes that saturate").choices({"x", "y", "z", "xy", "xz", "yz", "xyz"});
    f.field(&P::nan_start, "nan_start", "time from which the NaN burst begins").unit("s").range(0, 1e9);
    f.field(&P::nan_count, "nan_count", "samples in the NaN burst (0: none)").range(0, 1000000000);
    f.field(&P::stuck_axis, "stuck_axis", "axis that gets stuck").choices({"none", "x", "y", "z"});
    f.field(&P::stuck_start, "stuck_start", "time the axis gets stuck").unit("s").range(0, 1e9);
    f.field(&P::stuck_duration, "stuck_duration", "how long it stays stuck").unit("s").range(0, 1e9);
    f.field(&P::decimate, "decimate", "rate change: keep every N-th sample (1: all)").range(1, 1000000);
    f.field(&P::decimate_from, "decimate_from", "time from which the rate is divided").unit("s").range(0, 1e9);
    f.field(&P::backwards_at, "backwards_at", "time from which timestamps go backwards").unit("s").range(0, 1e9);
    f.field(&P::backwards_count, "backwards_count", "samples published with an earlier t (0: none)").range(0, 1000000000);
    f.field(&P::backwards_step, "backwards_step", "how much earlier their t is").unit("s").range(1e-9, 1e6);
    f.field(&P::report_interval, "report_interval", "how often the counts are published as an event (0: never)").unit("s").range(0, 1e9);
  }
};

class AccelFaults final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::vector3).describe("accelerometer samples (calibrated accel/accel, or rig/accel)");
    out_ = spec.output("out", MessageType::vector3, "the same samples with the faults applied");
    spec.params(params_, "accelerometer faults");
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    const double t = time_to_seconds(m.t);
    if (params_.report_interval > 0 && t >= next_report_) {
      const std::string now = tally();
      if (now != last_tally_ && samples_ > 0) note(ctx, "so far: " + now);
      last_tally_ = now;
      next_report_ = (std::floor(t / params_.report_interval) + 1) * params_.report_interval;
    }
    ++samples_;
    if (params_.decimate > 1 && t >= params_.decimate_from) {
      if (kept_since_ == 0) note(ctx, "rate divided by " + std::to_string(params_.decimate) + " from t=" + std::to_string(t) + " s");
      if (kept_since_++ % params_.decimate != 0) {
        ++decimated_;
        ctx.count_drop();
        return;
      }
    }
    Vector3 v = m.as<Vector3>();
    Time out_t = m.t;
    if (params_.backwards_count > 0 && backwards_ == static_cast<std::uint64_t>(params_.backwards_count) && !backwards_over_) {
      backwards_over_ = true;
      note(ctx, "timestamps in order again at t=" + std::to_string(t) + " s after " + std::to_string(backwards_) + " early ones");
    }
    if (params_.backwards_count > 0 && t >= params_.backwards_at && backwards_ < static_cast<std::uint64_t>(params_.backwards_count)) {
      if (backwards_ == 0)
        note(ctx, std::to_string(params_.backwards_count) + " timestamps " + std::to_string(params_.backwards_step) +
                      " s early from t=" + std::to_string(t) + " s");
      ++backwards_;
      out_t -= seconds_to_time(params_.backwards_step);
    }
    double* axis = params_.stuck_axis == "x" ? &v.x : params_.stuck_axis == "y" ? &v.y : params_.stuck_axis == "z" ? &v.z : nullptr;
    if (axis) {
      if (params_.stuck_duration > 0 && t >= params_.stuck_start && t < params_.stuck_start + params_.stuck_duration) {
        if (!stuck_value_) {
          stuck_value_ = have_last_ ? last_axis_ : *axis;
          note(ctx, "axis " + params_.stuck_axis + " stuck at " + std::to_string(*stuck_value_) + " from t=" + std::to_string(t) +
                        " s for " + std::to_string(params_.stuck_duration) + " s");
        }
        ++stuck_;
        *axis = *stuck_value_;
      } else {
        if (stuck_value_ && !stuck_over_) {
          stuck_over_ = true;
          note(ctx, "axis " + params_.stuck_axis + " free again at t=" + std::to_string(t) + " s after " + std::to_string(stuck_) +
                        " stuck samples");
        }
        last_axis_ = *axis;
        have_last_ = true;
      }
    }
    if (params_.limit > 0) {
      const double l = params_.limit;
      bool clipped = false;
      for (const auto& [name, value] : {std::pair{'x', &v.x}, std::pair{'y', &v.y}, std::pair{'z', &v.z}}) {
        if (params_.limit_axes.find(name) == std::string::npos || std::abs(*value) <= l) continue;
        clipped = true;
        *value = std::clamp(*value, -l, l);
      }
      if (clipped) {
        if (clipped_ == 0)
          note(ctx, "saturating " + params_.limit_axes + " at +-" + std::to_string(l) + ", first at t=" + std::to_string(t) + " s");
        ++clipped_;
      }
    }
    if (params_.nan_count > 0 && nan_ == static_cast<std::uint64_t>(params_.nan_count) && !nan_over_) {
      nan_over_ = true;
      note(ctx, "NaN burst over at t=" + std::to_string(t) + " s after " + std::to_string(nan_) + " samples");
    }
    if (params_.nan_count > 0 && t >= params_.nan_start && nan_ < static_cast<std::uint64_t>(params_.nan_count)) {
      if (nan_ == 0) note(ctx, std::to_string(params_.nan_count) + " NaN samples from t=" + std::to_string(t) + " s");
      ++nan_;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      v = Vector3{nan, nan, nan};
    }
    ctx.publish(out_, out_t, v);
  }


 private:
  static void note(Context& ctx, const std::string& text) { ctx.event(text); }
  std::string tally() const {
    return std::to_string(samples_) + " samples, " + std::to_string(decimated_) + " decimated, " + std::to_string(backwards_) +
           " backwards, " + std::to_string(stuck_) + " stuck, " + std::to_string(clipped_) + " clipped, " +
           std::to_string(nan_) + " NaN";
  }

  InputPort in_;
  OutputPort out_;
  AccelFaultParams params_;

  std::uint64_t samples_ = 0, decimated_ = 0, backwards_ = 0, stuck_ = 0, clipped_ = 0, nan_ = 0, kept_since_ = 0;
  std::optional<double> stuck_value_;
  double last_axis_ = 0.0;
  double next_report_ = 0;
  std::string last_tally_;
  bool have_last_ = false, nan_over_ = false, stuck_over_ = false, backwards_over_ = false;
};

}  // namespace

KindDescriptor accel_kind() {
  return kind<AccelFaults>("faults.accel",
                           "injects accelerometer faults: saturation, a NaN burst, a stuck axis, a rate change, backwards timestamps");
}

}  // namespace tipcast::faults
