// basic.probe: counts what it receives and checks it, for tests and sanity checks in
// pipelines. A failed check throws, which the runtime reports with the node's name.
//
//   in (any) --> [basic.probe]
//
// Checks: `t` never decreases (monotonic), scalar values within [min, max], at least
// min_count and at most max_count messages by the end. `throw_at` makes the probe throw
// on its N-th message, to exercise the runtime's error policies.
#include <limits>
#include <string>

#include "kinds.hpp"
#include "tipcast/message_codec.hpp"

namespace tipcast::basic {

namespace {

class Probe final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::any).describe("anything");
    spec.param(monotonic_, "monotonic", true, "require non-decreasing t");
    spec.param(min_, "min", -std::numeric_limits<double>::max(), "lowest scalar value allowed");
    spec.param(max_, "max", std::numeric_limits<double>::max(), "highest scalar value allowed");
    spec.param(min_count_, "min_count", 0, "messages required by the end").min(0);
    spec.param(max_count_, "max_count", -1, "messages allowed by the end (negative: no limit)");
    spec.param(throw_at_, "throw_at", -1, "throw on this message number, 1-based (negative: never)");
  }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    ++count_;
    if (throw_at_ >= 0 && count_ == throw_at_) {
      throw std::runtime_error("probe: throw_at reached at message " + std::to_string(count_));
    }
    if (monotonic_ && count_ > 1 && m.t < last_t_) {
      throw std::runtime_error("probe: t went backwards from " + format_time(last_t_) + " to " + format_time(m.t));
    }
    last_t_ = m.t;
    if (const auto* s = std::get_if<Scalar>(&m.payload)) {
      // Shortest exact text: std::to_string would print the default bounds (+-DBL_MAX)
      // with 300 digits and round small values to 0.000000.
      if (s->value < min_) {
        std::string what("probe: value ");
        throw std::runtime_error(what.append(format_double(s->value)).append(" is below min ").append(format_double(min_)));
      }
      if (s->value > max_) {
        std::string what("probe: value ");
        throw std::runtime_error(what.append(format_double(s->value)).append(" is above max ").append(format_double(max_)));
      }
    }
  }
  void finish(Context&) override {
    if (count_ < min_count_) {
      throw std::runtime_error("probe: received " + std::to_string(count_) + " messages, expected at least " +
                               std::to_string(min_count_.get()));
    }
    if (max_count_ >= 0 && count_ > max_count_) {
      throw std::runtime_error("probe: received " + std::to_string(count_) + " messages, expected at most " +
                               std::to_string(max_count_.get()));
    }
  }

 private:
  InputPort in_;
  Param<bool> monotonic_;
  Param<double> min_, max_;
  Param<std::int64_t> min_count_, max_count_, throw_at_;
  std::int64_t count_ = 0;
  Time last_t_ = 0;
};

}  // namespace

KindDescriptor probe_kind() { return kind<Probe>("basic.probe", "counts and checks the messages it receives"); }

}  // namespace tipcast::basic
