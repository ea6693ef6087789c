// Test-only plugin: test.sequence publishes exactly the rows a test lists, so tests can feed
// nodes messages at chosen times, including ones no real source would produce (a capture
// time that goes backwards, a prediction for a chosen target time).
//
//   (source) --> [test.sequence] --> out (type)
//
// Row i is published with t = t[i], delivered at t_avail[i] (default t[i]); its payload is
// made from value[i]:
//   scalar      value
//   estimate    {value, rate 0, variance 0}
//   prediction  {t_target[i] (default t[i]), value, variance 0}
//   truth       tip_w = v, tip_w_dot = 10 v, tip_w_ddot = 100 v, base_d = -v, base_v = -10 v, base_a = -100 v
//   vector3     {v, 2 v, 3 v}
//   count       round(v)
#include <cmath>
#include <iterator>

#include "tipcast/plugin.hpp"

namespace {

using namespace tipcast;

class Sequence final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    spec.param(type_, "type", "scalar", "payload type")
        .choices({"scalar", "estimate", "prediction", "truth", "vector3", "count"});
    spec.param(t_, "t", std::vector<double>{}, "capture time of each row").unit("s");
    spec.param(t_avail_, "t_avail", std::vector<double>{}, "delivery time of each row (empty: t)").unit("s");
    spec.param(value_, "value", std::vector<double>{}, "value of each row");
    spec.param(t_target_, "t_target", std::vector<double>{}, "prediction target of each row (empty: t)").unit("s");
  }

  void configure(ConfigureContext& ctx) override {
    const std::size_t n = t_.get().size();
    if (value_.get().size() != n) throw ConfigError("value needs one entry per t", "value");
    if (!t_avail_.get().empty() && t_avail_.get().size() != n) throw ConfigError("t_avail needs one entry per t", "t_avail");
    if (!t_target_.get().empty() && t_target_.get().size() != n) throw ConfigError("t_target needs one entry per t", "t_target");
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0 && delivery(i) < delivery(i - 1)) throw ConfigError("delivery times must not decrease", "t_avail");
      if (delivery(i) < seconds_to_time(t_.get()[i])) throw ConfigError("t_avail must not be before t", "t_avail");
    }
    type_enum_ = *message_type_from_name(type_.get());
    out_ = ctx.add_output("out", type_enum_);
  }

  void process(Context& ctx) override {
    while (next_ < t_.get().size() && delivery(next_) <= ctx.now()) {
      ctx.publish(out_, seconds_to_time(t_.get()[next_]), payload(next_), delivery(next_));
      ++next_;
    }
    if (next_ < t_.get().size()) ctx.wake_at(delivery(next_));
  }

 private:
  Time delivery(std::size_t i) const {
    return seconds_to_time(t_avail_.get().empty() ? t_.get()[i] : t_avail_.get()[i]);
  }

  Payload payload(std::size_t i) const {
    const double v = value_.get()[i];
    switch (type_enum_) {
      case MessageType::estimate:
        return Estimate{v, 0.0, 0.0};
      case MessageType::prediction:
        return Prediction{seconds_to_time(t_target_.get().empty() ? t_.get()[i] : t_target_.get()[i]), v, 0.0};
      case MessageType::truth:
        return Truth{v, 10 * v, 100 * v, -v, -10 * v, -100 * v};
      case MessageType::vector3:
        return Vector3{v, 2 * v, 3 * v};
      case MessageType::count:
        return Count{static_cast<std::int64_t>(std::llround(v))};
      default:
        return Scalar{v};
    }
  }

  Param<std::string> type_;
  Param<std::vector<double>> t_, t_avail_, value_, t_target_;
  MessageType type_enum_ = MessageType::scalar;
  OutputPort out_;
  std::size_t next_ = 0;
};

const KindDescriptor kKinds[] = {
    kind<Sequence>("test.sequence", "publishes the listed rows at their delivery times (tests only)"),
};

}  // namespace

TIPCAST_PLUGIN("testnodes", "0.0.1", kKinds)
