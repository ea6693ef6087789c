// eval.score: scores an estimate or a prediction against a reference (usually the rig's
// truth), for the run summary's `metrics` (docs/recording-format.md#metrics). eval.prediction_error and
// eval.estimate_error are the same node with its value input typed (prediction, estimate),
// so a pipeline that wires the wrong stream fails validation instead of scoring nonsense.
//
//   value     (scalar | estimate | prediction) --+
//                                                 +--> [eval.score] --> error (scalar)
//   reference (scalar | estimate | truth)      --+                --> rmse  (scalar, every report_interval)
//
// Each value is compared with the reference at the value's time: `t` for scalars and
// estimates, `t_target` for predictions. The reference is interpolated linearly between
// its two samples around that time; a value whose time the reference has not reached
// yet waits for it. Values before `warmup` seconds, or where the reference has a gap
// longer than `max_gap`, are not scored. rms_truth_m is the RMS of the reference over
// the scored samples: what always predicting "no deflection" would score. The running RMSE
// (eq. 4.1) so far is published on `rmse` every `report_interval` seconds of scored time.
// The scores are in the unit of the quantity scored (`unit`, by default the unit of the
// truth `field`: m, m/s or m/s^2), which the summary and the printout carry; the `_m`
// names of the metrics are kept for every unit (docs/recording-format.md#metrics).
// For Prediction values the metrics add `coverage_95`: the share of the scored predictions
// with |value - reference| <= 1.96 sqrt(variance), which is 0.95 when the variance is honest
// (a NaN or negative variance counts as outside); absent for scalars and estimates.
#include <cmath>
#include <deque>

#include "tipcast/sdk/plugin.hpp"

namespace tipcast::eval {

namespace {

struct Sample {
  Time t;
  double v;
  double variance = 0;  ///< a prediction's; unused for other values
};

struct ScoreParams {
  std::string field = "tip_w";
  double warmup = 0.0;            ///< s
  double max_gap = 0.05;          ///< s
  double report_interval = 0.1;   ///< s
  std::string unit;

  static void describe(FieldList<ScoreParams>& f) {
    f.field(&ScoreParams::field, "field", "truth field used as the reference")
        .choices({"tip_w", "tip_w_dot", "tip_w_ddot", "base_d", "base_v", "base_a"});
    f.field(&ScoreParams::warmup, "warmup", "values before this time are not scored").unit("s").min(0);
    f.field(&ScoreParams::max_gap, "max_gap", "longest reference gap to interpolate over").unit("s").range(1e-9, 1e6);
    f.field(&ScoreParams::report_interval, "report_interval", "how often the running RMSE is published").unit("s").range(1e-6, 1e6);
    f.field(&ScoreParams::unit, "unit",
            "SI unit of the quantity scored, for the summary and the printout (m, m/s, m/s^2, V, ...); "
            "empty: the unit of `field` (m for tip_w and base_d, m/s for tip_w_dot and base_v, m/s^2 for "
            "tip_w_ddot and base_a)");
  }
};

template <MessageType ValueType>
class Score final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    value_in_ = spec.input("value", ValueType)
                    .describe(ValueType == MessageType::any ? "scalar, estimate or prediction"
                                                            : std::string(message_type_name(ValueType)));
    reference_in_ = spec.input("reference", MessageType::any).describe("scalar, estimate or truth");
    error_out_ = spec.output("error", MessageType::scalar, "value minus reference, at the value's time");
    rmse_out_ = spec.output("rmse", MessageType::scalar, "running RMSE of the scored values so far, in `unit`");
    spec.params(params_, "score");
  }

  void configure(ConfigureContext&) override {
    if (!params_.unit.empty()) {
      scored_unit_ = params_.unit;
      return;
    }
    const std::string& f = params_.field;
    scored_unit_ = f == "tip_w_dot" || f == "base_v" ? "m/s" : f == "tip_w_ddot" || f == "base_a" ? "m/s^2" : "m";
  }

  void process(Context& ctx) override {
    const Message& m = ctx.input();
    if (ctx.is(reference_in_)) {
      const auto v = reference_value(m);
      if (!v) throw std::runtime_error("reference input takes scalar, estimate or truth, got " +
                                       std::string(message_type_name(m.type())));
      if (!reference_.empty() && m.t <= reference_.back().t) return;  // out of order: ignore
      reference_.push_back({m.t, *v});
    } else {
      Time target = m.t;
      double value = 0, variance = 0;
      if (const auto* p = std::get_if<Prediction>(&m.payload)) {
        target = p->t_target;
        value = p->value;
        variance = p->variance;
        predictions_ = true;
      } else if (const auto* s = std::get_if<Scalar>(&m.payload)) {
        value = s->value;
      } else if (const auto* e = std::get_if<Estimate>(&m.payload)) {
        value = e->value;
      } else {
        throw std::runtime_error("value input takes scalar, estimate or prediction, got " +
                                 std::string(message_type_name(m.type())));
      }
      if (target >= seconds_to_time(params_.warmup)) pending_.push_back({target, value, variance});
    }
    resolve(ctx);
  }

  Metrics metrics() const override {
    // The summary's names end in _m for every unit (they were named for deflections);
    // `unit` says what the values are in.
    const double n = static_cast<double>(n_);
    Metrics out = {{"rmse_m", n_ > 0 ? std::sqrt(sum_sq_error_ / n) : 0.0},
                   {"max_abs_m", max_abs_},
                   {"n", static_cast<std::int64_t>(n_)},
                   {"rms_truth_m", n_ > 0 ? std::sqrt(sum_sq_truth_ / n) : 0.0},
                   {"unit", scored_unit_}};
    if (predictions_ && n_ > 0) out.push_back({"coverage_95", static_cast<double>(inside_95_) / n});
    return out;
  }

 private:
  std::optional<double> reference_value(const Message& m) const {
    if (const auto* s = std::get_if<Scalar>(&m.payload)) return s->value;
    if (const auto* e = std::get_if<Estimate>(&m.payload)) return e->value;
    if (const auto* t = std::get_if<Truth>(&m.payload)) {
      const std::string& f = params_.field;
      if (f == "tip_w") return t->tip_w;
      if (f == "tip_w_dot") return t->tip_w_dot;
      if (f == "tip_w_ddot") return t->tip_w_ddot;
      if (f == "base_d") return t->base_d;
      if (f == "base_v") return t->base_v;
      return t->base_a;
    }
    return std::nullopt;
  }

  /// Scores every pending value the reference now covers, oldest first.
  void resolve(Context& ctx) {
    while (!pending_.empty() && !reference_.empty() && reference_.back().t >= pending_.front().t) {
      const Sample value = pending_.front();
      pending_.pop_front();
      // Drop reference samples that no later value can need (values arrive in time order).
      while (reference_.size() >= 2 && reference_[1].t <= value.t) reference_.pop_front();
      const Sample& a = reference_.front();
      if (a.t > value.t) continue;  // before the first reference sample
      double ref = a.v;
      if (a.t < value.t) {
        const Sample& b = reference_[1];
        if (b.t - a.t > seconds_to_time(params_.max_gap)) continue;
        ref = a.v + (b.v - a.v) * static_cast<double>(value.t - a.t) / static_cast<double>(b.t - a.t);
      }
      const double err = value.v - ref;
      sum_sq_error_ += err * err;
      sum_sq_truth_ += ref * ref;
      max_abs_ = std::max(max_abs_, std::fabs(err));
      if (std::fabs(err) <= 1.96 * std::sqrt(value.variance)) ++inside_95_;  // NaN (negative variance): outside
      ++n_;
      ctx.publish(error_out_, value.t, Scalar{err}, std::max(ctx.now(), value.t));
      if (next_report_ < 0 || value.t >= next_report_) {
        ctx.publish(rmse_out_, value.t, Scalar{std::sqrt(sum_sq_error_ / static_cast<double>(n_))}, std::max(ctx.now(), value.t));
        next_report_ = value.t + seconds_to_time(params_.report_interval);
      }
    }
  }

  InputPort value_in_, reference_in_;
  OutputPort error_out_, rmse_out_;
  ScoreParams params_;
  std::string scored_unit_ = "m";
  Time next_report_ = -1;
  std::deque<Sample> reference_;
  std::deque<Sample> pending_;
  double sum_sq_error_ = 0, sum_sq_truth_ = 0, max_abs_ = 0;
  std::int64_t n_ = 0;
  bool predictions_ = false;     ///< the value input carried Predictions: report coverage_95
  std::int64_t inside_95_ = 0;   ///< scored predictions inside their 95 % interval
};

const KindDescriptor kKinds[] = {
    kind<Score<MessageType::any>>("eval.score", "RMSE and max error of an estimate or prediction against a reference"),
    kind<Score<MessageType::prediction>>("eval.prediction_error",
                                         "RMSE and max error of predictions against the truth at their target time"),
    kind<Score<MessageType::estimate>>("eval.estimate_error", "RMSE and max error of estimates against the truth at their own time"),
};

}  // namespace

}  // namespace tipcast::eval

TIPCAST_PLUGIN("eval", "0.1.0", tipcast::eval::kKinds)
