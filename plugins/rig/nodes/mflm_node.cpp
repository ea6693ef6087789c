// rig.mflm: the simulated test rig (issue 4; docs/conventions.md#the-simulated-rigs-outputs).
//
//   (source) --> [rig.mflm] --> voltage (scalar, 1 kHz)   motor input voltage, V
//                           --> encoder (count, 1 kHz)    driving wheel's encoder count
//                           --> truth   (truth, 2 kHz)    tip w (lag positive) and rates, platform d, v, a
//                           --> accel   (vector3, 11 kHz) tip accelerometer MMA7260Q, raw x, y, z voltages
//                           --> ir_tip  (scalar, 2.5 kHz) Sharp GP2Y0A21YK output voltage, distance to the tip
//                           --> ir_platform (scalar, 60 Hz) Sharp GP2Y0A710K0F on the platform, distance to a wall ahead
//                           --> camera  (image, 57-60 fps) tip-LED frames, t mid-exposure, t_avail + ~0.097 s
//                           --> webcam  (image, 30 fps)    upward webcam: ceiling marker, t mid-exposure, t_avail + 0.05 s
//
// The truth dynamics are tipcast::rig::MflmRig (plugins/rig/include/tipcast/rig/): every
// constant is a parameter here under the name RigParams::describe gives it. Parameters, one
// described struct per group: the drive (the shared models::VoltageSchedule plus the
// profile and the disturbances), the rig's constants (RigParams), the node's own streams
// (MflmNodeParams), each sensor's options (their library structs). The node wakes at each
// output sample time, integrates the rig up to it and samples it. The camera (led_camera.hpp)
// samples the tip at its blur instants across each exposure and publishes the frame at
// the last one, to be delivered at its t_avail. The webcam (webcam.hpp) does the same with
// the platform position across its 33 ms exposure.
//
// Input (`drive`): `step` (the default), a step (`voltage` from `step_start` for
// `step_duration`), or `voltage_profile` [t0, V0, t1, V1, ...] when given; `cycle`, the
// repeating 40 s drive cycle of tipcast/models/drive_cycle.hpp (the predictors know the same one),
// its levels multiples of `voltage` (`step_start`, `step_duration` unused; a
// `voltage_profile` with it is refused):
//
//   | from (s) | to (s) | x voltage | V at 2.68 | what                          |
//   |  0       |  1     |  0        |  0        | at rest                       |
//   |  1       |  7     |  1        |  2.68     | forward                       |
//   |  7       | 10     |  0        |  0        | stop                          |
//   | 10       | 16     | -1        | -2.68     | reverse                       |
//   | 16       | 19     |  0        |  0        | stop                          |
//   | 19       | 24     |  0.5      |  1.34     | slow forward                  |
//   | 24       | 26     |  0        |  0        | stop                          |
//   | 26       | 31     | -0.5      | -1.34     | slow reverse                  |
//   | 31       | 33     |  0        |  0        | stop                          |
//   | 33       | 36     |  1.25     |  3.35     | fast forward                  |
//   | 36       | 39     | -1.25     | -3.35     | reversal with no stop between |
//   | 39       | 40     |  0        |  0        | stop, then it starts again    |
//
// `disturbances` is a YAML list of
//   {kind: halt, t: 8, duration: 4}             platform held still (section 6.2.4)
//   {kind: push, t: 5, impulse: 0.2, duration: 0.02}   force pulse, N s forward
//   {kind: payload, t: 12, payload: 0.03}       tip payload changes, kg
//   {kind: jerks, t: 6, duration: 1, impulse: 0.05, count: 4}   a train of `count` 10 ms
//       pushes of alternating sign (+, -, +, ...) spread evenly over `duration`: the
//       "unknown jerking" of the platform section 6.5.2 blames for errors at low voltage
// Encoder: floor(wheel angle * counts_per_rev / 2 pi) plus an error walk: each edge the
// encoder passes is, with probability `encoder_error_rate`, lost or counted twice (half
// each), from a generator seeded by the node's seed; so same seed, same counts.
// Accelerometer (accelerometer.hpp) and IR sensor (ir_range.hpp) draw from their own
// generators, derived from the node's seed and a per-sensor tag: the encoder's errors do
// not depend on them. Their samples are taken at their own instants on the ns grid
// (k * 1e9 / rate rounded, like every stream here); the truth there is the rig's linear
// interpolation between its 100 us steps (MflmRig::sample), and the accelerometer's
// filter and bias advance once per sample with dt = 1 / accel_rate exactly.
#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/plugin.hpp"
#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/rig/led_camera.hpp"
#include "sensor_node_params.hpp"
#include "tipcast/rig/ir_range.hpp"
#include "tipcast/rig/mflm_rig.hpp"
#include "tipcast/rig/webcam.hpp"

namespace tipcast::rig {

KindDescriptor beam_bench_kind(), linear_track_kind();  // beam_bench_node.cpp, linear_track_node.cpp

namespace {

/// The motor input: the run's voltage schedule (shared with the predictors) or a scripted
/// profile, and the scripted disturbances.
struct MflmDriveParams {
  models::VoltageSchedule schedule;  ///< the step, the cycle or the scripted voltage_profile
  YamlText disturbances{"[]"};       ///< list of {kind, t, ...} (parse_disturbances)

  static void describe(FieldList<MflmDriveParams>& f) {
    using P = MflmDriveParams;
    f.fields_of(&P::schedule);
    f.field(&P::disturbances, "disturbances",
            "scripted disturbances: list of {kind: halt|push|jerks|payload, t, duration, impulse, payload, count}");
  }

  std::optional<FieldProblem> validate() const { return schedule.validate(); }

  /// The input voltage as a function of time: the profile when given, else the schedule.
  VoltageFunction voltage_function() const { return schedule.voltage_function(); }
};

/// rig.mflm's own: the beam's start, a clamped base, the voltage and encoder streams.
struct MflmNodeParams {
  double initial_tip_deflection = 0.0;   ///< m
  bool hold_base = false;
  double encoder_rate = 1000.0;          ///< Hz
  double voltage_rate = 1000.0;          ///< Hz
  double encoder_counts_per_rev = 2248.8;
  double encoder_error_rate = 2e-4;      ///< per edge

  static void describe(FieldList<MflmNodeParams>& f) {
    using P = MflmNodeParams;
    f.field(&P::initial_tip_deflection, "initial_tip_deflection", "tip deflection released at t = 0 (static shape)")
        .unit("m")
        .range(-0.3, 0.3);
    f.field(&P::hold_base, "hold_base", "clamp the platform for the whole run (beam alone)");
    f.field(&P::encoder_rate, "encoder_rate", "encoder sample rate").unit("Hz").range(1, 1e6);
    f.field(&P::voltage_rate, "voltage_rate", "voltage sample rate").unit("Hz").range(1, 1e6);
    f.field(&P::encoder_counts_per_rev, "encoder_counts_per_rev", "encoder counts per wheel revolution").range(1, 1e7);
    f.field(&P::encoder_error_rate, "encoder_error_rate", "probability that an edge is lost or counted twice").range(0, 0.5);
  }
};

class MflmNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    voltage_out_ = spec.output("voltage", MessageType::scalar, "motor input voltage, V");
    encoder_out_ = spec.output("encoder", MessageType::count, "driving wheel's encoder count");
    truth_out_ = spec.output("truth", MessageType::truth,
                             "tip deflection w (m, lag positive) and rates, platform position, velocity, acceleration");
    camera_out_ = spec.output("camera", MessageType::image,
                              "tip-LED camera frames (8-bit), t mid-exposure, t_avail after the processing lag");
    accel_out_ = spec.output("accel", MessageType::vector3,
                             "tip accelerometer raw output voltages x (along the vibration), y, z (facing gravity), V");
    ir_out_ = spec.output("ir_tip", MessageType::scalar, "short-range IR sensor output voltage (distance to the tip), V");
    ir_platform_out_ = spec.output("ir_platform", MessageType::scalar,
                                   "long-range IR sensor output voltage (platform to the wall ahead, 1-5.5 m), V");
    webcam_out_ = spec.output("webcam", MessageType::image,
                              "upward webcam frames (8-bit) of the ceiling marker, t mid-exposure, t_avail after the lag");
    spec.params(drive_, "drive");
    spec.params(constants_, "rig constants");
    spec.params(node_, "rig.mflm");
    spec.params(truth_, "truth stream");
    spec.params(accel_params_, "accelerometer");
    spec.params(ir_params_, "tip IR sensor");
    spec.params(ir_platform_, "long-range IR sensor");
    spec.params(camera_params_, "tip-LED camera");
    spec.params(webcam_params_, "webcam");
  }

  void configure(ConfigureContext&) override {
    rig_.emplace(constants_, drive_.voltage_function(), parse_disturbances());
    if (node_.initial_tip_deflection != 0.0) rig_->set_tip_deflection(node_.initial_tip_deflection);
    rig_->hold_base(node_.hold_base);
    // Computed, not parameters: the accelerometer feels the rig's gravity; the LED's row
    // is the frame's middle.
    accel_params_.gravity = constants_.gravity;
    camera_params_.y_spot = camera_params_.height / 2.0;
    accel_.reset();
    ir_.reset();
    ir_platform_sensor_.reset();
    camera_ = CameraDriver{};
    webcam_.reset();
    streams_ = {{voltage_out_, node_.voltage_rate},  {encoder_out_, node_.encoder_rate}, {truth_out_, truth_.truth_rate},
                {accel_out_, accel_params_.rate},    {ir_out_, ir_params_.rate},         {ir_platform_out_, ir_platform_.sensor.rate}};
  }

  void process(Context& ctx) override {
    if (!seeded_) {
      rng_.seed(ctx.seed());
      seeded_ = true;
    }
    if (!accel_) accel_.emplace(accel_params_, ctx.seed());
    if (!ir_) ir_.emplace(ir_params_, ctx.seed());
    if (!ir_platform_sensor_) ir_platform_sensor_.emplace(ir_platform_.sensor, ctx.seed(), 4);
    if (!camera_.started()) camera_.start(camera_params_, ctx.seed());
    if (!webcam_) webcam_.emplace(webcam_params_, ctx.seed());
    const Time now = ctx.now();
    rig_->advance_to(now);
    const RigTruth s = rig_->sample(now);
    Time next = -1;
    for (auto& st : streams_) {
      if (st.next() == now) {
        publish(ctx, st.port, now, s);
        ++st.k;
      }
      const Time n = st.next();
      if (n <= ctx.end_time() && (next < 0 || n < next)) next = n;
    }
    camera_.step(ctx, camera_out_, now, s.tip_w);
    const Time camera_next = camera_.next();
    if (camera_next <= ctx.end_time() && (next < 0 || camera_next < next)) next = camera_next;
    const Time webcam_next = webcam_step(ctx, now, s);
    if (webcam_next <= ctx.end_time() && (next < 0 || webcam_next < next)) next = webcam_next;
    if (next >= 0) ctx.wake_at(next);
  }

 private:
  struct Stream {
    OutputPort port;
    double rate;
    std::uint64_t k = 0;
    Time next() const { return static_cast<Time>(std::llround(static_cast<double>(k) * 1e9 / rate)); }
  };

  /// The same for the webcam, with the platform position at its blur instants.
  Time webcam_step(Context& ctx, Time now, const RigTruth& s) {
    const WebcamFrameTiming* f = &webcam_->next();
    if (f->blur_times[webcam_x_.size()] == now) {
      webcam_x_.push_back(s.base_d);
      if (webcam_x_.size() == f->blur_times.size()) {
        if (!f->dropped) ctx.publish(webcam_out_, f->mid, make_image(webcam_->render(webcam_x_)), f->available);
        webcam_x_.clear();
        webcam_->advance();
        f = &webcam_->next();
      }
    }
    return f->blur_times[webcam_x_.size()];
  }

  void publish(Context& ctx, OutputPort port, Time t, const RigTruth& s) {
    if (port.index == voltage_out_.index) {
      ctx.publish(port, t, Scalar{s.voltage});
    } else if (port.index == encoder_out_.index) {
      ctx.publish(port, t, Count{encoder_count(s.wheel_angle)});
    } else if (port.index == accel_out_.index) {
      const auto v = accel_->sample(tip_specific_force(s, accel_params_.gravity));
      ctx.publish(port, t, Vector3{v[0], v[1], v[2]});
    } else if (port.index == ir_out_.index) {
      ctx.publish(port, t, Scalar{ir_->sample(s)});
    } else if (port.index == ir_platform_out_.index) {
      ctx.publish(port, t, Scalar{ir_platform_sensor_->sample_distance(ir_platform_.wall - s.base_d)});
    } else {
      ctx.publish(port, t, Truth{s.tip_w, s.tip_w_dot, s.tip_w_ddot, s.base_d, s.base_v, s.base_a});
    }
  }

  std::int64_t encoder_count(double wheel_angle) {
    const auto ideal =
        static_cast<std::int64_t>(std::floor(wheel_angle * node_.encoder_counts_per_rev / (2.0 * std::numbers::pi)));
    const std::int64_t delta = ideal - last_ideal_;
    last_ideal_ = ideal;
    if (node_.encoder_error_rate > 0) {
      const std::int64_t dir = delta > 0 ? 1 : -1;
      for (std::int64_t e = 0; e < std::abs(delta); ++e) {
        if (uniform_(rng_) < node_.encoder_error_rate) error_ += (uniform_(rng_) < 0.5 ? -dir : dir);
      }
    }
    return ideal + error_;
  }

  std::vector<Disturbance> parse_disturbances() const {
    std::vector<Disturbance> out;
    YAML::Node root;
    try {
      root = YAML::Load(drive_.disturbances.text);
    } catch (const YAML::Exception& e) {
      throw ConfigError(std::string("disturbances: ").append(e.what()), "disturbances");
    }
    if (!root || root.IsNull()) return out;
    if (!root.IsSequence()) throw ConfigError("disturbances must be a list", "disturbances");
    for (const auto& item : root) {
      auto num = [&](const char* key, double def, bool required) {
        if (!item[key]) {
          if (required) throw ConfigError(std::string("disturbance needs '").append(key).append("'"), "disturbances");
          return def;
        }
        try {
          return item[key].as<double>();
        } catch (const YAML::Exception&) {
          throw ConfigError(std::string("disturbance '").append(key).append("' must be a number"), "disturbances");
        }
      };
      if (!item.IsMap() || !item["kind"]) throw ConfigError("each disturbance is a map with a 'kind'", "disturbances");
      const std::string kind = item["kind"].as<std::string>();
      Disturbance d;
      d.t = num("t", 0, true);
      if (d.t < 0) throw ConfigError("disturbance t must be >= 0", "disturbances");
      if (kind == "halt") {
        d.kind = Disturbance::Kind::halt;
        d.duration = num("duration", 0, true);
      } else if (kind == "push") {
        d.kind = Disturbance::Kind::push;
        d.value = num("impulse", 0, true);
        d.duration = num("duration", 0.02, false);
      } else if (kind == "jerks") {
        const double span = num("duration", 0, true), impulse = num("impulse", 0, true), count = num("count", 4, false);
        if (!(span > 0)) throw ConfigError("disturbance duration must be > 0", "disturbances");
        if (!(count >= 1 && count <= 1000 && count == std::floor(count)))
          throw ConfigError("jerks count must be a whole number from 1 to 1000", "disturbances");
        const int n = static_cast<int>(count);
        const double pulse = std::min(0.01, span / n);
        for (int i = 0; i < n; ++i) {
          Disturbance push;
          push.kind = Disturbance::Kind::push;
          push.t = d.t + span * i / n;
          push.duration = pulse;
          push.value = (i % 2 == 0) ? impulse : -impulse;
          out.push_back(push);
        }
        continue;
      } else if (kind == "payload") {
        d.kind = Disturbance::Kind::payload;
        d.value = num("payload", 0, true);
        if (d.value < 0 || d.value > 10) throw ConfigError("disturbance payload must be 0 to 10 kg", "disturbances");
      } else {
        throw ConfigError(std::string("unknown disturbance kind '").append(kind).append("' (halt, push, jerks, payload)"),
                          "disturbances");
      }
      if (d.kind != Disturbance::Kind::payload && !(d.duration > 0))
        throw ConfigError("disturbance duration must be > 0", "disturbances");
      out.push_back(d);
    }
    return out;
  }

  OutputPort voltage_out_, encoder_out_, truth_out_, accel_out_, ir_out_, ir_platform_out_, camera_out_, webcam_out_;
  // Parameters, each struct a group of the node's schema (setup()).
  MflmDriveParams drive_;
  RigParams constants_;
  MflmNodeParams node_;
  TruthStreamParams truth_;
  AccelerometerParams accel_params_;
  IrRangeParams ir_params_;
  LongRangeIrParams ir_platform_;
  LedCameraParams camera_params_;
  WebcamParams webcam_params_;
  // State.
  std::optional<MflmRig> rig_;
  std::optional<Accelerometer> accel_;
  std::optional<IrRangeSensor> ir_;
  std::optional<IrRangeSensor> ir_platform_sensor_;
  CameraDriver camera_;
  std::optional<Webcam> webcam_;
  std::vector<double> webcam_x_;
  std::vector<Stream> streams_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  bool seeded_ = false;
  std::int64_t last_ideal_ = 0, error_ = 0;
};

const KindDescriptor kKinds[] = {
    kind<MflmNode>("rig.mflm", "simulated test rig: motor, platform and flexible beam truth, voltage, encoder, accelerometer, IR, tip-LED camera, webcam"),
    beam_bench_kind(),
    linear_track_kind(),
};

}  // namespace

}  // namespace tipcast::rig

TIPCAST_PLUGIN("rig", "0.1.0", tipcast::rig::kKinds)
