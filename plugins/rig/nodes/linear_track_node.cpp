// rig.linear_track: the tip accelerometer carried along a straight path at a set speed,
// as on the KUKA robot of thesis section 3.1.7, with the carriage's exact motion as the
// reference position.
//
//   (source) --> [rig.linear_track] --> accel (vector3, 11 kHz) MMA7260Q raw x (along the path), y, z (facing gravity) voltages
//                                   --> truth (truth, 2 kHz)    carriage position, velocity, acceleration as base_d,
//                                                                base_v, base_a; tip fields 0
//
// Motion: at rest at 0 until `start`, then a trapezoidal speed profile over `length`
// (default 0.8 m): constant `acceleration` up to `speed`, cruise, the same deceleration to
// rest at `length`, where it stays. speed^2 / acceleration must not exceed the length
// (else the cruise speed is never reached: a configuration error). The accelerometer
// (accelerometer.hpp: AccelerometerParams, the same parameters as rig.mflm's) feels the carriage's
// acceleration on x and gravity on z; it draws from its own seeded generators, the motion
// has no randomness.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "sensor_node_params.hpp"
#include "tipcast/models/constant_bounds.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/plugin.hpp"
#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/rig/mflm_rig.hpp"

namespace tipcast::rig {

namespace {

/// rig.linear_track's own: the carriage's trapezoidal motion and the gravity its
/// accelerometer feels on z.
struct LinearTrackParams {
  double speed = 0.25;        ///< m/s
  double acceleration = 2.0;  ///< m/s^2
  double length = 0.8;        ///< m
  double start = 1.0;         ///< s
  double gravity = 9.81;      ///< m/s^2

  static void describe(FieldList<LinearTrackParams>& f) {
    using P = LinearTrackParams;
    f.field(&P::speed, "speed", "cruise speed (section 3.1.7: 5 cm/s to 2 m/s)").unit("m/s").range(0.05, 2.0);
    f.field(&P::acceleration, "acceleration", "acceleration and deceleration at the ends of the path")
        .unit("m/s^2")
        .range(0.01, 100);
    f.field(&P::length, "length", "path length").unit("m").range(0.01, 10);
    f.field(&P::start, "start", "time the carriage starts moving").unit("s").range(0, 1e6);
    f.field(&P::gravity, "gravity", "gravitational acceleration (on z)")
        .unit("m/s^2")
        .range(models::bounds::kGravity.min, models::bounds::kGravity.max);
  }

  /// The cruise speed must be reached within the path: speed^2 / acceleration <= length.
  std::optional<FieldProblem> validate() const {
    if (speed * speed / acceleration > length)
      return FieldProblem{"acceleration", "must be at least speed^2 / length: speed " + std::to_string(speed) +
                                              " m/s cannot be reached within the " + std::to_string(length) + " m path"};
    return std::nullopt;
  }
};

class LinearTrackNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    accel_out_ = spec.output("accel", MessageType::vector3,
                             "accelerometer raw output voltages x (along the path), y, z (facing gravity), V");
    truth_out_ = spec.output("truth", MessageType::truth,
                             "carriage position, velocity, acceleration along the path (base_d, base_v, base_a); tip fields 0");
    spec.params(track_, "rig.linear_track");
    spec.params(truth_, "truth stream");
    spec.params(accel_params_, "accelerometer");
  }

  void configure(ConfigureContext&) override {
    const double v = track_.speed, a = track_.acceleration, l = track_.length;
    t_accel_ = v / a;
    t_cruise_ = (l - v * t_accel_) / v;
    accel_params_.gravity = track_.gravity;  // computed: the accelerometer feels the track's gravity
    accel_k_ = truth_k_ = 0;
    sensor_.reset();
  }

  void process(Context& ctx) override {
    if (!sensor_) sensor_.emplace(accel_params_, ctx.seed());
    const Time now = ctx.now();
    const RigTruth s = motion(time_to_seconds(now));
    if (at(truth_k_, truth_.truth_rate) == now) {
      ctx.publish(truth_out_, now, Truth{0.0, 0.0, 0.0, s.base_d, s.base_v, s.base_a});
      ++truth_k_;
    }
    if (at(accel_k_, accel_params_.rate) == now) {
      const auto v = sensor_->sample(tip_specific_force(s, accel_params_.gravity));
      ctx.publish(accel_out_, now, Vector3{v[0], v[1], v[2]});
      ++accel_k_;
    }
    Time next = -1;
    for (const Time n : {at(truth_k_, truth_.truth_rate), at(accel_k_, accel_params_.rate)}) {
      if (n <= ctx.end_time() && (next < 0 || n < next)) next = n;
    }
    if (next >= 0) ctx.wake_at(next);
  }

 private:
  static Time at(std::uint64_t k, double rate) { return static_cast<Time>(std::llround(static_cast<double>(k) * 1e9 / rate)); }

  /// The carriage at time t (s): position, velocity, acceleration (tip fields 0).
  RigTruth motion(double t) const {
    const double v = track_.speed, a = track_.acceleration;
    const double t1 = t_accel_, t2 = t1 + t_cruise_, t3 = t2 + t_accel_;
    const double d1 = 0.5 * a * t1 * t1;
    const double u = t - track_.start;
    RigTruth s;
    if (u <= 0) return s;
    if (u < t1) {
      s.base_d = 0.5 * a * u * u;
      s.base_v = a * u;
      s.base_a = a;
    } else if (u < t2) {
      s.base_d = d1 + v * (u - t1);
      s.base_v = v;
    } else if (u < t3) {
      const double r = t3 - u;  // time to the stop
      s.base_d = track_.length - 0.5 * a * r * r;
      s.base_v = a * r;
      s.base_a = -a;
    } else {
      s.base_d = track_.length;
    }
    return s;
  }

  OutputPort accel_out_, truth_out_;
  LinearTrackParams track_;
  TruthStreamParams truth_;
  AccelerometerParams accel_params_;
  std::optional<Accelerometer> sensor_;
  double t_accel_ = 0.0, t_cruise_ = 0.0;
  std::uint64_t accel_k_ = 0, truth_k_ = 0;
};

}  // namespace

KindDescriptor linear_track_kind() {
  return kind<LinearTrackNode>("rig.linear_track",
                               "bench rig: the accelerometer carried along a straight path at a set speed (KUKA robot); accel, reference truth");
}

}  // namespace tipcast::rig
