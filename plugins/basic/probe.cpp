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

struct ProbeParams {
  bool monotonic = true;
  double min = -std::numeric_limits<double>::max();
  double max = std::numeric_limits<double>::max();
  std::int64_t min_count = 0;
  std::int64_t max_count = -1;
  std::int64_t throw_at = -1;

  static void describe(FieldList<ProbeParams>& f) {
    f.field(&ProbeParams::monotonic, "monotonic", "require non-decreasing t");
    f.field(&ProbeParams::min, "min", "lowest scalar value allowed");
    f.field(&ProbeParams::max, "max", "highest scalar value allowed");
    f.field(&ProbeParams::min_count, "min_count", "messages required by the end").min(0);
    f.field(&ProbeParams::max_count, "max_count", "messages allowed by the end (negative: no limit)");
    f.field(&ProbeParams::throw_at, "throw_at", "throw on this message number, 1-based (negative: never)");
  }
};

class Probe final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    in_ = spec.input("in", MessageType::any).describe("anything");
    spec.params(p_, "probe");
  }
  void process(Context& ctx) override {
    const Message& m = ctx.input();
    ++count_;
    if (p_.throw_at >= 0 && count_ == p_.throw_at) {
      throw std::runtime_error("probe: throw_at reached at message " + std::to_string(count_));
    }
    if (p_.monotonic && count_ > 1 && m.t < last_t_) {
      throw std::runtime_error("probe: t went backwards from " + format_time(last_t_) + " to " + format_time(m.t));
    }
    last_t_ = m.t;
    if (const auto* s = std::get_if<Scalar>(&m.payload)) {
      // Shortest exact text: std::to_string would print the default bounds (+-DBL_MAX)
      // with 300 digits and round small values to 0.000000.
      if (s->value < p_.min) {
        std::string what("probe: value ");
        throw std::runtime_error(what.append(format_double(s->value)).append(" is below min ").append(format_double(p_.min)));
      }
      if (s->value > p_.max) {
        std::string what("probe: value ");
        throw std::runtime_error(what.append(format_double(s->value)).append(" is above max ").append(format_double(p_.max)));
      }
    }
  }
  void finish(Context&) override {
    if (count_ < p_.min_count) {
      throw std::runtime_error("probe: received " + std::to_string(count_) + " messages, expected at least " +
                               std::to_string(p_.min_count));
    }
    if (p_.max_count >= 0 && count_ > p_.max_count) {
      throw std::runtime_error("probe: received " + std::to_string(count_) + " messages, expected at most " +
                               std::to_string(p_.max_count));
    }
  }

 private:
  InputPort in_;
  ProbeParams p_;
  std::int64_t count_ = 0;
  Time last_t_ = 0;
};

}  // namespace

KindDescriptor probe_kind() { return kind<Probe>("basic.probe", "counts and checks the messages it receives"); }

}  // namespace tipcast::basic
