// rig.beam_bench: the beam alone, clamped to a fixed base and released from an initial tip
// deflection (thesis section 5.5, results 6.1: 4, 5, 8, 10 cm, payloads 0 to 60 g).
//
//   (source) --> [rig.beam_bench] --> truth  (truth, 2 kHz)     tip w (m, lag positive) and rates; base fields 0
//                                 --> ir_tip (scalar, 2.5 kHz)  Sharp GP2Y0A21YK output voltage, distance to the tip
//                                 --> camera (image, 57-60 fps) tip-LED frames, t mid-exposure, t_avail + ~0.097 s
//
// The beam is rig.mflm's (tipcast::rig::MflmRig with the base held for ever: same modes,
// D.12 calibration, damping and amplitude softening; every rig constant is a parameter
// under its RigParams name, `payload` and the D.12 table among them), released at t = 0 from rest in
// its static shape under a tip force with tip deflection `initial_deflection`. The IR
// sensor sits on the fixed base `ir_standoff` ahead of the tip at rest (d = standoff + w),
// the camera at the beam's root; their parameters are rig.mflm's (sensor_node_params.hpp).
// Sensors draw from their own seeded generators; the beam has no randomness.
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "sensor_node_params.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/plugin.hpp"
#include "tipcast/rig/mflm_rig.hpp"

namespace tipcast::rig {

namespace {

/// rig.beam_bench's own: where the beam is released from.
struct BeamBenchParams {
  double initial_deflection = 0.08;  ///< m

  static void describe(FieldList<BeamBenchParams>& f) {
    f.field(&BeamBenchParams::initial_deflection, "initial_deflection",
            "tip deflection the beam is released from at t = 0 (thesis: 0.04, 0.05, 0.08, 0.10 m)")
        .unit("m")
        .range(-0.15, 0.15);
  }
};

class BeamBenchNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    truth_out_ = spec.output("truth", MessageType::truth, "tip deflection w (m, lag positive) and rates; the base is fixed (0)");
    ir_out_ = spec.output("ir_tip", MessageType::scalar, "short-range IR sensor output voltage (distance to the tip), V");
    camera_out_ = spec.output("camera", MessageType::image,
                              "tip-LED camera frames (8-bit), t mid-exposure, t_avail after the processing lag");
    spec.params(bench_, "rig.beam_bench");
    spec.params(truth_, "truth stream");
    spec.params(constants_, "rig constants");
    spec.params(ir_params_, "tip IR sensor");
    spec.params(camera_params_, "tip-LED camera");
  }

  void configure(ConfigureContext&) override {
    rig_.emplace(constants_, step_voltage(0.0, 0.0, 0.0));
    rig_->hold_base(true);
    rig_->set_tip_deflection(bench_.initial_deflection);
    camera_params_.y_spot = camera_params_.height / 2.0;  // computed: the LED's row is the frame's middle
    truth_k_ = ir_k_ = 0;
    ir_sensor_.reset();
    camera_driver_ = CameraDriver{};
  }

  void process(Context& ctx) override {
    if (!ir_sensor_) ir_sensor_.emplace(ir_params_, ctx.seed());
    if (!camera_driver_.started()) camera_driver_.start(camera_params_, ctx.seed());
    const Time now = ctx.now();
    rig_->advance_to(now);
    const RigTruth s = rig_->sample(now);
    if (at(truth_k_, truth_.truth_rate) == now) {
      ctx.publish(truth_out_, now, Truth{s.tip_w, s.tip_w_dot, s.tip_w_ddot, 0.0, 0.0, 0.0});
      ++truth_k_;
    }
    if (at(ir_k_, ir_params_.rate) == now) {
      ctx.publish(ir_out_, now, Scalar{ir_sensor_->sample(s)});
      ++ir_k_;
    }
    camera_driver_.step(ctx, camera_out_, now, s.tip_w);
    Time next = -1;
    for (const Time n : {at(truth_k_, truth_.truth_rate), at(ir_k_, ir_params_.rate), camera_driver_.next()}) {
      if (n <= ctx.end_time() && (next < 0 || n < next)) next = n;
    }
    if (next >= 0) ctx.wake_at(next);
  }

 private:
  /// Sample k of a stream at `rate` on the ns grid (like every rig stream).
  static Time at(std::uint64_t k, double rate) { return static_cast<Time>(std::llround(static_cast<double>(k) * 1e9 / rate)); }

  OutputPort truth_out_, ir_out_, camera_out_;
  BeamBenchParams bench_;
  TruthStreamParams truth_;
  RigParams constants_;
  IrRangeParams ir_params_;
  LedCameraParams camera_params_;
  std::optional<MflmRig> rig_;
  std::optional<IrRangeSensor> ir_sensor_;
  CameraDriver camera_driver_;
  std::uint64_t truth_k_ = 0, ir_k_ = 0;
};

}  // namespace

KindDescriptor beam_bench_kind() {
  return kind<BeamBenchNode>("rig.beam_bench",
                             "bench rig: the beam clamped to a fixed base, released from an initial tip deflection; truth, IR, tip-LED camera");
}

}  // namespace tipcast::rig
