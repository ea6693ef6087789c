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

#include "tipcast/sdk/plugin.hpp"

namespace {

using namespace tipcast;

struct SequenceParams {
  std::string type = "scalar";
  std::vector<double> t, t_avail, value, t_target;

  static void describe(FieldList<SequenceParams>& f) {
    f.field(&SequenceParams::type, "type", "payload type").choices({"scalar", "estimate", "prediction", "truth", "vector3", "count"});
    f.field(&SequenceParams::t, "t", "capture time of each row").unit("s");
    f.field(&SequenceParams::t_avail, "t_avail", "delivery time of each row (empty: t)").unit("s");
    f.field(&SequenceParams::value, "value", "value of each row");
    f.field(&SequenceParams::t_target, "t_target", "prediction target of each row (empty: t)").unit("s");
  }
  Time delivery(std::size_t i) const { return seconds_to_time(t_avail.empty() ? t[i] : t_avail[i]); }
  /// One entry per row in each list; rows delivered in order, none before its capture time.
  std::optional<FieldProblem> validate() const {
    const std::size_t n = t.size();
    if (value.size() != n) return FieldProblem{"value", "needs one entry per t"};
    if (!t_avail.empty() && t_avail.size() != n) return FieldProblem{"t_avail", "needs one entry per t"};
    if (!t_target.empty() && t_target.size() != n) return FieldProblem{"t_target", "needs one entry per t"};
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0 && delivery(i) < delivery(i - 1)) return FieldProblem{"t_avail", "delivery times must not decrease"};
      if (delivery(i) < seconds_to_time(t[i])) return FieldProblem{"t_avail", "must not be before t"};
    }
    return std::nullopt;
  }
};

class Sequence final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    spec.params(p_, "sequence");
  }

  void configure(ConfigureContext& ctx) override {
    type_enum_ = *message_type_from_name(p_.type);
    out_ = ctx.add_output("out", type_enum_);
  }

  void process(Context& ctx) override {
    while (next_ < p_.t.size() && p_.delivery(next_) <= ctx.now()) {
      ctx.publish(out_, seconds_to_time(p_.t[next_]), payload(next_), p_.delivery(next_));
      ++next_;
    }
    if (next_ < p_.t.size()) ctx.wake_at(p_.delivery(next_));
  }

 private:

  Payload payload(std::size_t i) const {
    const double v = p_.value[i];
    switch (type_enum_) {
      case MessageType::estimate:
        return Estimate{v, 0.0, 0.0};
      case MessageType::prediction:
        return Prediction{seconds_to_time(p_.t_target.empty() ? p_.t[i] : p_.t_target[i]), v, 0.0};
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

  SequenceParams p_;
  MessageType type_enum_ = MessageType::scalar;
  OutputPort out_;
  std::size_t next_ = 0;
};

const KindDescriptor kKinds[] = {
    kind<Sequence>("test.sequence", "publishes the listed rows at their delivery times (tests only)"),
};

}  // namespace

TIPCAST_PLUGIN("testnodes", "0.0.1", kKinds)
