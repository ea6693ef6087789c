// rig.linear_track: the tip accelerometer carried along a straight path at a set speed,
// as on the KUKA robot of thesis section 3.1.7, with the carriage's exact motion as the
// reference position.
//
//   (source) --> [rig.linear_track] --> accel (vector3, 11 kHz) MMA7260Q raw x (along the path), y, z (facing gravity) voltages
//                                   --> truth (truth, 2 kHz)    carriage position, velocity, acceleration as base_d,
//                                                                base_v, base_a; tip fields 0
//
// Motion: at rest at 0 until `start`, then a speed profile over `length` (default 0.8 m) to
// rest at `length`, where it stays. `profile`:
//   trapezoid (default)  constant `acceleration` up to `speed`, cruise, the same deceleration;
//                        speed^2 / acceleration must not exceed the length.
//   s_curve              jerk-limited, as a robot controller drives a linear move: the
//                        acceleration ramps at `jerk` up to at most `acceleration` and back to 0
//                        (a triangle when speed <= acceleration^2 / jerk: no constant-acceleration
//                        phase, as the thesis's KUKA at 1 m/s, section 4.1.5; a short plateau above,
//                        as at 2 m/s), cruise, the mirror image to rest. Each ramp covers
//                        speed * (ramp time) / 2; both together must fit in the length.
// (Else the cruise speed is never reached: a configuration error.)
// The truth is published over the whole run, or with truth_after_stop: false only until the
// carriage stops, so that an eval.score on it scores the travel (the thesis's errors are at
// "the end of the 0.8 m travel", section 4.1.5) and not the rest after it. The accelerometer
// (accelerometer.hpp: AccelerometerParams, the same parameters as rig.mflm's) feels the carriage's
// acceleration on x and gravity on z; it draws from its own seeded generators, the motion
// has no randomness.
#include <algorithm>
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
  std::string profile = "trapezoid";
  double jerk = 50.0;             ///< m/s^3 (s_curve only)
  bool truth_after_stop = true;   ///< false: no truth once the carriage has stopped

  /// s_curve: time of each jerk phase, of the constant-acceleration plateau, and the peak
  /// acceleration (the trapezoid: no jerk phase, plateau speed / acceleration).
  struct Ramp {
    double t_jerk, t_plateau, peak;
    double duration() const { return 2.0 * t_jerk + t_plateau; }
  };
  Ramp ramp() const {
    if (profile != "s_curve") return {0.0, speed / acceleration, acceleration};
    if (speed <= acceleration * acceleration / jerk) {
      const double tj = std::sqrt(speed / jerk);
      return {tj, 0.0, jerk * tj};
    }
    return {acceleration / jerk, speed / acceleration - acceleration / jerk, acceleration};
  }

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
    f.field(&P::profile, "profile",
            "speed profile: trapezoid (constant acceleration) or s_curve (jerk-limited, as a robot's linear move)")
        .choices({"trapezoid", "s_curve"});
    f.field(&P::jerk, "jerk", "s_curve: rate of change of the acceleration").unit("m/s^3").range(0.01, 1e6);
    f.field(&P::truth_after_stop, "truth_after_stop",
            "publish the truth after the carriage has stopped (false: a score covers the travel only)");
  }

  /// The cruise speed must be reached within the path: speed^2 / acceleration <= length
  /// (s_curve: speed times the ramp's duration <= length).
  std::optional<FieldProblem> validate() const {
    if (profile == "s_curve") {
      if (speed * ramp().duration() > length)
        return FieldProblem{"jerk", "speed " + std::to_string(speed) + " m/s with acceleration " + std::to_string(acceleration) +
                                        " m/s^2 and this jerk cannot be reached within the " + std::to_string(length) +
                                        " m path (raise acceleration or jerk)"};
      return std::nullopt;
    }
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
    ramp_ = track_.ramp();
    t_accel_ = track_.profile == "s_curve" ? ramp_.duration() : v / a;
    t_cruise_ = (l - v * t_accel_) / v;
    t_stop_ = seconds_to_time(track_.start + 2.0 * t_accel_ + t_cruise_);
    accel_params_.gravity = track_.gravity;  // computed: the accelerometer feels the track's gravity
    accel_k_ = truth_k_ = 0;
    sensor_.reset();
  }

  void process(Context& ctx) override {
    if (!sensor_) sensor_.emplace(accel_params_, ctx.seed());
    const Time now = ctx.now();
    const RigTruth s = motion(time_to_seconds(now));
    const bool truth_on = track_.truth_after_stop || at(truth_k_, truth_.truth_rate) <= t_stop_;
    if (truth_on && at(truth_k_, truth_.truth_rate) == now) {
      ctx.publish(truth_out_, now, Truth{0.0, 0.0, 0.0, s.base_d, s.base_v, s.base_a});
      ++truth_k_;
    }
    if (at(accel_k_, accel_params_.rate) == now) {
      const auto v = sensor_->sample(tip_specific_force(s, accel_params_.gravity));
      ctx.publish(accel_out_, now, Vector3{v[0], v[1], v[2]});
      ++accel_k_;
    }
    Time next = -1;
    const Time next_truth = at(truth_k_, truth_.truth_rate);
    const bool more_truth = track_.truth_after_stop || next_truth <= t_stop_;
    for (const Time n : {more_truth ? next_truth : Time{-1}, at(accel_k_, accel_params_.rate)}) {
      if (n >= 0 && n <= ctx.end_time() && (next < 0 || n < next)) next = n;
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
    if (track_.profile == "s_curve") {
      if (u < t1) {
        ramp_up(u, s);
      } else if (u < t2) {
        s.base_d = ramp_up(t1, s) + v * (u - t1);
        s.base_v = v;
        s.base_a = 0.0;
      } else if (u < t3) {
        const double r = t3 - u;  // time to the stop: the ramp up mirrored
        s.base_d = track_.length - ramp_up(r, s);
        s.base_a = -s.base_a;
      } else {
        s.base_d = track_.length;
      }
      return s;
    }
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

  /// The s_curve's ramp from rest, `tau` s after its start: sets base_v and base_a, returns
  /// the distance covered (also in base_d).
  double ramp_up(double tau, RigTruth& s) const {
    const double j = track_.jerk, tj = ramp_.t_jerk, tp = ramp_.t_plateau, ap = ramp_.peak, tr = ramp_.duration();
    const double v1 = 0.5 * j * tj * tj, d1 = j * tj * tj * tj / 6.0;
    if (tau < tj) {
      s.base_a = j * tau;
      s.base_v = 0.5 * j * tau * tau;
      s.base_d = j * tau * tau * tau / 6.0;
    } else if (tau < tj + tp) {
      const double h = tau - tj;
      s.base_a = ap;
      s.base_v = v1 + ap * h;
      s.base_d = d1 + v1 * h + 0.5 * ap * h * h;
    } else {
      const double r = std::max(0.0, tr - tau);  // the first jerk phase mirrored
      s.base_a = j * r;
      s.base_v = track_.speed - 0.5 * j * r * r;
      s.base_d = 0.5 * track_.speed * tr - track_.speed * r + j * r * r * r / 6.0;
    }
    return s.base_d;
  }

  OutputPort accel_out_, truth_out_;
  LinearTrackParams track_;
  TruthStreamParams truth_;
  AccelerometerParams accel_params_;
  std::optional<Accelerometer> sensor_;
  double t_accel_ = 0.0, t_cruise_ = 0.0;
  LinearTrackParams::Ramp ramp_{};
  Time t_stop_ = 0;
  std::uint64_t accel_k_ = 0, truth_k_ = 0;
};

}  // namespace

KindDescriptor linear_track_kind() {
  return kind<LinearTrackNode>("rig.linear_track",
                               "bench rig: the accelerometer carried along a straight path at a set speed (KUKA robot); accel, reference truth");
}

}  // namespace tipcast::rig
