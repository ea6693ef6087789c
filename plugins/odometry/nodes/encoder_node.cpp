// odometry.encoder: platform displacement and velocity from the driving wheel's encoder
// count (thesis section 3.3.1 eq. 3.12, Appendix D.10).
//
//   count (count) --> [odometry.encoder] --> position (scalar)  pi D counts / counts_per_rev since the first sample, m
//                                        --> velocity (scalar)  D.10's rule, windowed; 0 after zero_after s still, m/s
//
// The computation (counter unwrapping, eq. 3.12, the velocity rule and why it departs from
// D.10's code) is tipcast::odometry::EncoderOdometry, documented in tipcast/odometry/encoder.hpp.
// Both outputs are published for every count sample with its `t` and `t_avail`. A sample not
// later than the previous one, or outside a wrapping counter's range, is dropped and counted
// (`dropped`), with a warning (Context::warn) the first time for each of the two reasons. Raw A/B channel samples go through
// odometry.quadrature first; set counts_per_rev to match its decoding.
#include <optional>
#include <string>

#include "kinds.hpp"
#include "tipcast/sdk/node.hpp"
#include "tipcast/odometry/encoder.hpp"

namespace tipcast::odometry {

namespace {

class EncoderNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    count_in_ = spec.input("count", MessageType::count).describe("encoder counter value (rig/encoder, 1 kHz)");
    position_out_ = spec.output("position", MessageType::scalar, "wheel displacement since the first sample (eq. 3.12), m");
    velocity_out_ = spec.output("velocity", MessageType::scalar, "platform velocity (D.10), m/s");
    spec.params(params_, "wheel encoder");
  }

  void configure(ConfigureContext&) override { odo_.emplace(params_); }  // validated: cannot throw

  void on_parameter_changed(std::string_view) override { odo_->set_velocity_timing(params_.zero_after, params_.window); }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    const auto r = odo_->add(time_to_seconds(m.t), m.as<Count>().count);
    if (!r) {
      ctx.count_drop();
      const bool order = odo_->last_error() == EncoderError::out_of_order;
      bool& reported = order ? reported_order_ : reported_range_;
      if (!reported) {
        reported = true;
        ctx.warn(order ? std::string("encoder: a count sample not later than the previous one (dropped and counted); "
                                     "check the time stamps of the node feeding `count`")
                       : std::string("encoder: a count outside the counter's range (dropped and counted); check counter_bits"));
      }
      return;
    }
    ctx.publish(position_out_, m.t, Scalar{r->position}, m.t_avail);
    ctx.publish(velocity_out_, m.t, Scalar{r->velocity}, m.t_avail);
  }

 private:
  InputPort count_in_;
  OutputPort position_out_, velocity_out_;
  EncoderParams params_;
  std::optional<EncoderOdometry> odo_;
  bool reported_order_ = false, reported_range_ = false;
};

}  // namespace

KindDescriptor encoder_kind() {
  return kind<EncoderNode>("odometry.encoder", "platform displacement (eq. 3.12) and velocity (D.10) from the wheel encoder's count");
}

}  // namespace tipcast::odometry
