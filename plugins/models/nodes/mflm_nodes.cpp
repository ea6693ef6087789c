// model.platform, model.mflm and model.beam: the thesis's models as nodes.
//
//   voltage (scalar, V) --> [model.platform] --> velocity, acceleration (m/s^2), position (m)
//   voltage (scalar, V) --> [model.mflm]     --> velocity (m/s), deflection (m),
//                                               deflection_rate, acceleration, position
//   accel (scalar, m/s^2) --> [model.beam]   --> deflection (m), rate (m/s)
//
// Equations: eq. 3.48 with the load torque of eq. 3.39 as in Appendix D.11 (platform),
// eq. 3.128 (beam on the platform); see tipcast/models/mflm_model.hpp. Parameters: the
// physical constants, the parts of MflmParams (thesis values by default, or a preset),
// with `dead_zone` among the load torque's.
// Each input sample advances the model from the previous sample's time with the previous
// value held (zero-order hold, exact); outputs carry the input's time. A sample older
// than the previous one is dropped and counted, with a warning (Context::warn) the first time.
// Signed voltages drive the platform both ways (the load torque resists the motion, either
// way: a negative step is the mirror of the positive one); with `dead_zone: false`, D.11's
// linear transfer function, written for positive voltages, the load torque still pushes
// backwards under a negative voltage: the first negative sample is warned about.
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "model_params.hpp"
#include "tipcast/sdk/plugin.hpp"

namespace tipcast::models {

KindDescriptor vibration_fit_kind();  // vibration_fit_node.cpp

namespace {

/// Advances `advance(value, h)` over the gap since the last sample; false for a sample
/// that goes back in time.
template <class Advance>
bool hold_and_advance(HeldInput& held, const Message& m, Advance&& advance) {
  const double value = m.as<Scalar>().value;
  if (held.started && m.t < held.t) return false;
  if (held.started) advance(held.value, time_to_seconds(m.t - held.t));
  held.started = true;
  held.t = m.t;
  held.value = value;
  return true;
}

/// Counts a sample older than the previous one, and says so the first time.
void drop_out_of_order(Context& ctx, HeldInput& held, const char* input) {
  ctx.count_drop();
  if (held.warned) return;
  held.warned = true;
  ctx.warn(std::string("samples older than the previous one on `") + input +
           "` are dropped (counted in dropped): the model only runs forward; check the node feeding `" + input + "`");
}

class PlatformNode : public Node {
 public:
  explicit PlatformNode(bool with_beam) : with_beam_(with_beam) {}
  void setup(NodeSpec& spec) override {
    in_ = spec.input("voltage", MessageType::scalar).describe("motor input voltage, V");
    velocity_ = spec.output("velocity", MessageType::scalar, "platform velocity, m/s (eq. 3.50)");
    if (with_beam_) {
      deflection_ = spec.output("deflection", MessageType::scalar, "tip deflection w relative to the base, m (eq. 3.128)");
      deflection_rate_ = spec.output("deflection_rate", MessageType::scalar, "dw/dt, m/s");
    }
    accel_ = spec.output("acceleration", MessageType::scalar, "platform acceleration, m/s^2");
    position_ = spec.output("position", MessageType::scalar, "platform position, m");
    spec.params(preset_, "preset");
    spec.params(params_.motor, "motor (Table 4.4)");
    spec.params(params_.load, "load torque (D.11)");
    spec.params(params_.vehicle, "vehicle (Table 5.3)");
    if (with_beam_) spec.params(params_.beam, "beam (Table 5.1)");
    spec.params(static_cast<TipPayload&>(params_.beam), "tip payload");
  }
  void configure(ConfigureContext& ctx) override {
    if (const auto preset = load_preset(ctx, preset_)) {
      fill_unset<MotorConstants>(ctx, *preset);
      fill_unset<LoadTorqueParams>(ctx, *preset);
      fill_unset<VehicleParams>(ctx, *preset);
      if (with_beam_) fill_unset<BeamParams>(ctx, *preset);
      fill_unset<TipPayload>(ctx, *preset);
    }
    try {
      model_.emplace(params_);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    if (!hold_and_advance(held_, m, [&](double v, double h) { model_->advance(v, h); })) {
      drop_out_of_order(ctx, held_, "voltage");
      return;
    }
    if (!params_.load.dead_zone && held_.value < 0.0 && !negative_warned_) {
      negative_warned_ = true;
      ctx.warn("negative voltage with dead_zone: false (D.11's linear transfer function, for positive voltages): its load "
               "torque still pushes backwards, adding to a reverse drive instead of resisting it; use dead_zone: true (the "
               "default) for signed voltages");
    }
    ctx.publish(velocity_, m.t, Scalar{model_->velocity()});
    if (with_beam_) {
      ctx.publish(deflection_, m.t, Scalar{model_->state().deflection});
      ctx.publish(deflection_rate_, m.t, Scalar{model_->state().deflection_rate});
    }
    // The acceleration for the voltage now applied.
    ctx.publish(accel_, m.t, Scalar{acceleration_for(held_.value)});
    ctx.publish(position_, m.t, Scalar{model_->state().position});
  }

 private:
  double acceleration_for(double voltage) {
    // Zero-length step: applies the new voltage's at-rest/breakaway logic without moving.
    model_->advance(voltage, 0.0);
    return model_->acceleration();
  }
  bool with_beam_;
  InputPort in_;
  OutputPort velocity_, deflection_, deflection_rate_, accel_, position_;
  PresetParams preset_;
  MflmParams params_;  ///< the platform kind leaves the beam's constants at their defaults
  std::optional<MflmModel> model_;
  HeldInput held_;
  bool negative_warned_ = false;
};

class PlatformOnly final : public PlatformNode {
 public:
  PlatformOnly() : PlatformNode(false) {}
};
class Mflm final : public PlatformNode {
 public:
  Mflm() : PlatformNode(true) {}
};

class BeamNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("accel", MessageType::scalar).describe("base (platform) acceleration, m/s^2");
    deflection_ = spec.output("deflection", MessageType::scalar, "tip deflection w relative to the base, m");
    rate_ = spec.output("rate", MessageType::scalar, "dw/dt, m/s");
    spec.params(preset_, "preset");
    spec.params(params_, "beam (Table 5.1)");
    spec.params(static_cast<TipPayload&>(params_), "tip payload");
  }
  void configure(ConfigureContext& ctx) override {
    if (const auto preset = load_preset(ctx, preset_)) {
      fill_unset<BeamParams>(ctx, *preset);
      fill_unset<TipPayload>(ctx, *preset);
    }
    try {
      beam_.emplace(params_);
    } catch (const std::invalid_argument& e) {
      throw ConfigError(e.what());
    }
  }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    if (!hold_and_advance(held_, m, [&](double a, double h) { beam_->advance(a, h); })) {
      drop_out_of_order(ctx, held_, "accel");
      return;
    }
    ctx.publish(deflection_, m.t, Scalar{beam_->deflection()});
    ctx.publish(rate_, m.t, Scalar{beam_->rate()});
  }

 private:
  InputPort in_;
  OutputPort deflection_, rate_;
  PresetParams preset_;
  BeamParams params_;
  std::optional<BeamDynamics> beam_;
  HeldInput held_;
};

const KindDescriptor kKinds[] = {
    kind<PlatformOnly>("model.platform", "thesis platform model: DC motor and load torque, eq. 3.48 (D.11), exact"),
    kind<Mflm>("model.mflm", "thesis mobile flexible manipulator: platform eq. 3.48 driving the beam eq. 3.128"),
    kind<BeamNode>("model.beam", "flexible beam on the platform, eq. 3.128, driven by the base acceleration"),
    vibration_fit_kind(),
};

}  // namespace

}  // namespace tipcast::models

TIPCAST_PLUGIN("models", "0.1.0", tipcast::models::kKinds)
