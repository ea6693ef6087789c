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
#include "tipcast/node.hpp"

namespace tipcast::faults {

namespace {

class AccelFaults final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::vector3).describe("accelerometer samples (calibrated accel/accel, or rig/accel)");
    out_ = spec.output("out", MessageType::vector3, "the same samples with the faults applied");
    spec.param(limit_, "limit", 0.0, "saturation: the axes of limit_axes clipped to +-limit (0: none)").range(0, 1e9);
    spec.param(limit_axes_, "limit_axes", "xyz", "the axes that saturate").choices({"x", "y", "z", "xy", "xz", "yz", "xyz"});
    spec.param(nan_start_, "nan_start", 0.0, "time from which the NaN burst begins").unit("s").range(0, 1e9);
    spec.param(nan_count_, "nan_count", std::int64_t{0}, "samples in the NaN burst (0: none)").range(0, 1000000000);
    spec.param(stuck_axis_, "stuck_axis", "none", "axis that gets stuck").choices({"none", "x", "y", "z"});
    spec.param(stuck_start_, "stuck_start", 0.0, "time the axis gets stuck").unit("s").range(0, 1e9);
    spec.param(stuck_duration_, "stuck_duration", 0.0, "how long it stays stuck").unit("s").range(0, 1e9);
    spec.param(decimate_, "decimate", std::int64_t{1}, "rate change: keep every N-th sample (1: all)").range(1, 1000000);
    spec.param(decimate_from_, "decimate_from", 0.0, "time from which the rate is divided").unit("s").range(0, 1e9);
    spec.param(backwards_at_, "backwards_at", 0.0, "time from which timestamps go backwards").unit("s").range(0, 1e9);
    spec.param(backwards_count_, "backwards_count", std::int64_t{0}, "samples published with an earlier t (0: none)").range(0, 1000000000);
    spec.param(backwards_step_, "backwards_step", 0.001, "how much earlier their t is").unit("s").range(1e-9, 1e6);
    spec.param(report_interval_, "report_interval", 5.0, "how often the counts are published as an event (0: never)").unit("s").range(0, 1e9);
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    const double t = time_to_seconds(m.t);
    if (report_interval_ > 0 && t >= next_report_) {
      const std::string now = tally();
      if (now != last_tally_ && samples_ > 0) note(ctx, "so far: " + now);
      last_tally_ = now;
      next_report_ = (std::floor(t / report_interval_) + 1) * report_interval_;
    }
    ++samples_;
    if (decimate_ > 1 && t >= decimate_from_) {
      if (kept_since_ == 0) note(ctx, "rate divided by " + std::to_string(decimate_.get()) + " from t=" + std::to_string(t) + " s");
      if (kept_since_++ % decimate_.get() != 0) {
        ++decimated_;
        ctx.count_drop();
        return;
      }
    }
    Vector3 v = m.as<Vector3>();
    Time out_t = m.t;
    if (backwards_count_ > 0 && backwards_ == static_cast<std::uint64_t>(backwards_count_.get()) && !backwards_over_) {
      backwards_over_ = true;
      note(ctx, "timestamps in order again at t=" + std::to_string(t) + " s after " + std::to_string(backwards_) + " early ones");
    }
    if (backwards_count_ > 0 && t >= backwards_at_ && backwards_ < static_cast<std::uint64_t>(backwards_count_.get())) {
      if (backwards_ == 0)
        note(ctx, std::to_string(backwards_count_.get()) + " timestamps " + std::to_string(backwards_step_.get()) +
                      " s early from t=" + std::to_string(t) + " s");
      ++backwards_;
      out_t -= seconds_to_time(backwards_step_);
    }
    double* axis = stuck_axis_.get() == "x" ? &v.x : stuck_axis_.get() == "y" ? &v.y : stuck_axis_.get() == "z" ? &v.z : nullptr;
    if (axis) {
      if (stuck_duration_ > 0 && t >= stuck_start_ && t < stuck_start_ + stuck_duration_) {
        if (!stuck_value_) {
          stuck_value_ = have_last_ ? last_axis_ : *axis;
          note(ctx, "axis " + stuck_axis_.get() + " stuck at " + std::to_string(*stuck_value_) + " from t=" + std::to_string(t) +
                        " s for " + std::to_string(stuck_duration_.get()) + " s");
        }
        ++stuck_;
        *axis = *stuck_value_;
      } else {
        if (stuck_value_ && !stuck_over_) {
          stuck_over_ = true;
          note(ctx, "axis " + stuck_axis_.get() + " free again at t=" + std::to_string(t) + " s after " + std::to_string(stuck_) +
                        " stuck samples");
        }
        last_axis_ = *axis;
        have_last_ = true;
      }
    }
    if (limit_ > 0) {
      const double l = limit_;
      bool clipped = false;
      for (const auto& [name, value] : {std::pair{'x', &v.x}, std::pair{'y', &v.y}, std::pair{'z', &v.z}}) {
        if (limit_axes_.get().find(name) == std::string::npos || std::abs(*value) <= l) continue;
        clipped = true;
        *value = std::clamp(*value, -l, l);
      }
      if (clipped) {
        if (clipped_ == 0)
          note(ctx, "saturating " + limit_axes_.get() + " at +-" + std::to_string(l) + ", first at t=" + std::to_string(t) + " s");
        ++clipped_;
      }
    }
    if (nan_count_ > 0 && nan_ == static_cast<std::uint64_t>(nan_count_.get()) && !nan_over_) {
      nan_over_ = true;
      note(ctx, "NaN burst over at t=" + std::to_string(t) + " s after " + std::to_string(nan_) + " samples");
    }
    if (nan_count_ > 0 && t >= nan_start_ && nan_ < static_cast<std::uint64_t>(nan_count_.get())) {
      if (nan_ == 0) note(ctx, std::to_string(nan_count_.get()) + " NaN samples from t=" + std::to_string(t) + " s");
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
  Param<double> limit_, nan_start_, stuck_start_, stuck_duration_, decimate_from_, backwards_at_, backwards_step_,
      report_interval_;
  Param<std::int64_t> nan_count_, decimate_, backwards_count_;
  Param<std::string> stuck_axis_, limit_axes_;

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
