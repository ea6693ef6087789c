// Test-only plugin for the eval tests: evaltest.predictions publishes the listed
// predictions, each with its own variance (test.sequence's predictions have none), so that
// eval.prediction_error's coverage_95 can be checked exactly.
//
//   (source) --> [evaltest.predictions] --> out (prediction)
//
// Row i: t = t[i] (delivered then), {t_target[i], value[i], variance[i]}.
#include "tipcast/sdk/plugin.hpp"

namespace {

using namespace tipcast;

struct RowsParams {
  std::vector<double> t, t_target, value, variance;

  static void describe(FieldList<RowsParams>& f) {
    f.field(&RowsParams::t, "t", "capture (and delivery) time of each row").unit("s");
    f.field(&RowsParams::t_target, "t_target", "target time of each row").unit("s");
    f.field(&RowsParams::value, "value", "predicted value of each row");
    f.field(&RowsParams::variance, "variance", "variance of each row");
  }
  std::optional<FieldProblem> validate() const {
    if (t_target.size() != t.size()) return FieldProblem{"t_target", "needs one entry per t"};
    if (value.size() != t.size()) return FieldProblem{"value", "needs one entry per t"};
    if (variance.size() != t.size()) return FieldProblem{"variance", "needs one entry per t"};
    return std::nullopt;
  }
};

class Rows final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    out_ = spec.output("out", MessageType::prediction, "the listed predictions");
    spec.params(p_, "rows");
  }

  void process(Context& ctx) override {
    while (next_ < p_.t.size() && seconds_to_time(p_.t[next_]) <= ctx.now()) {
      const Time t = seconds_to_time(p_.t[next_]);
      ctx.publish(out_, t, Prediction{seconds_to_time(p_.t_target[next_]), p_.value[next_], p_.variance[next_]}, t);
      ++next_;
    }
    if (next_ < p_.t.size()) ctx.wake_at(seconds_to_time(p_.t[next_]));
  }

 private:
  RowsParams p_;
  OutputPort out_;
  std::size_t next_ = 0;
};

const KindDescriptor kKinds[] = {
    kind<Rows>("evaltest.predictions", "publishes the listed predictions with their variances (tests only)"),
};

}  // namespace

TIPCAST_PLUGIN("evaltest", "0.0.1", kKinds)
