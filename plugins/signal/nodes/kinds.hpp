// The node kinds of the signal plugin (one file each) and what they share: the choice of
// scalar or vector3 streams and the checks every input sample passes.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "tipcast/sdk/plugin.hpp"

namespace tipcast::signal {

KindDescriptor accel_calibration_kind();
KindDescriptor lowpass_kind();
KindDescriptor moving_average_kind();
KindDescriptor savitzky_golay_kind();
KindDescriptor lowess_kind();
KindDescriptor walking_bias_kind();
KindDescriptor integrator_kind();
KindDescriptor displacement_kind();
KindDescriptor xcorr_delay_kind();
KindDescriptor axis_kind();

/// A stream of one number (scalar) or three filtered independently (vector3). Filter
/// nodes take `type: scalar | vector3` and type their `in` and `out` ports accordingly.
struct Channels {
  MessageType type = MessageType::scalar;
  int count() const { return type == MessageType::vector3 ? 3 : 1; }

  static std::vector<std::string> names() { return {"scalar", "vector3"}; }
  static MessageType parse(const std::string& name) {
    return name == "vector3" ? MessageType::vector3 : MessageType::scalar;
  }
  /// The message's numbers (one or three); false for another type.
  bool read(const Message& m, std::array<double, 3>& v) const {
    if (type == MessageType::vector3) {
      const auto* p = std::get_if<Vector3>(&m.payload);
      if (!p) return false;
      v = {p->x, p->y, p->z};
    } else {
      const auto* p = std::get_if<Scalar>(&m.payload);
      if (!p) return false;
      v[0] = p->value;
    }
    return true;
  }
  Payload make(const std::array<double, 3>& v) const {
    if (type == MessageType::vector3) return Vector3{v[0], v[1], v[2]};
    return Scalar{v[0]};
  }
};

/// The `type` parameter of a node that filters each axis of its stream alone (Channels).
struct StreamTypeParams {
  std::string type = "scalar";

  static void describe(FieldList<StreamTypeParams>& f) {
    f.field(&StreamTypeParams::type, "type", "stream type (vector3: each axis filtered)").choices(Channels::names());
  }
};

/// Accepts a sample when its numbers are finite and its time is later than the last
/// accepted one; otherwise counts a drop (NaN, inf, repeated or out-of-order times) and,
/// the first time for each of the two reasons, warns (Context::warn) naming the input.
class SampleGate {
 public:
  explicit SampleGate(std::string input = "in") : input_(std::move(input)) {}
  bool accept(Context& ctx, Time t, const std::array<double, 3>& v, int n) {
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(v[i])) return reject(ctx, warned_nonfinite_, "values that are not finite");
    }
    if (started_ && t <= last_) return reject(ctx, warned_order_, "samples not later than the previous one");
    started_ = true;
    last_ = t;
    return true;
  }
  bool accept(Context& ctx, Time t, double v) { return accept(ctx, t, {v, 0, 0}, 1); }
  void reset() { started_ = false; }
  bool started() const { return started_; }
  Time last() const { return last_; }

 private:
  bool reject(Context& ctx, bool& warned, const char* what) {
    ctx.count_drop();
    if (!warned) {
      warned = true;
      ctx.warn(std::string(what) + " on `" + input_ + "` are dropped (counted in dropped); check the node feeding `" + input_ + "`");
    }
    return false;
  }
  std::string input_;
  bool started_ = false, warned_nonfinite_ = false, warned_order_ = false;
  Time last_ = 0;
};

}  // namespace tipcast::signal
