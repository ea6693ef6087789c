// eval.score on hand-made signal pairs whose scores are known exactly.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/graph.hpp"
#include "tipcast/message_codec.hpp"
#include "tipcast/pipeline.hpp"
#include "tipcast/plugin_registry.hpp"
#include "tipcast/sweep.hpp"

namespace {

using namespace tipcast;
using tipcast_test::capture_times;
using tipcast_test::delivery_times;
using tipcast_test::ns;
using tipcast_test::Observed;
using tipcast_test::run_pipeline;
using tipcast_test::scalar_values;
using ::testing::HasSubstr;

/// value and reference from test.sequence rows, scored by `eval`.
std::string score_pipeline(const std::string& value, const std::string& reference, const std::string& params = "") {
  return "duration: 2\nnodes:\n"
         "  val: {kind: test.sequence, params: {" + value + "}}\n"
         "  ref: {kind: test.sequence, params: {" + reference + "}}\n"
         "  eval: {kind: eval.score, params: {" + params + "}, inputs: {value: val/out, reference: ref/out}}\n";
}

EvalMetrics metrics_of(const Observed& o, const std::string& node = "eval") {
  auto it = o.result.metrics.find(node);
  if (it == o.result.metrics.end()) throw std::runtime_error("no metrics for " + node);
  return eval_metrics_from_json(it->second);
}

// Reference 0, 2, 8 at 0, 0.2, 0.4 s; interpolated at the values' times 0.1 .. 0.4 s it is
// 1, 2, 5, 8. Values 1, 2, 3, 4 give errors 0, 0, -2, -4.
const std::string kValue = "t: [0.1, 0.2, 0.3, 0.4], value: [1, 2, 3, 4]";
const std::string kReference = "t: [0, 0.2, 0.4], value: [0, 2, 8]";

TEST(EvalScore, ComputesRmseMaxCountAndRmsTruthExactly) {
  const Observed o = run_pipeline(score_pipeline(kValue, kReference, "max_gap: 1"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const EvalMetrics m = metrics_of(o);
  EXPECT_EQ(m.n, 4);
  EXPECT_DOUBLE_EQ(m.rmse_m, std::sqrt(20.0 / 4));
  EXPECT_DOUBLE_EQ(m.max_abs_m, 4.0);
  EXPECT_DOUBLE_EQ(m.rms_truth_m, std::sqrt((1.0 + 4.0 + 25.0 + 64.0) / 4));

  // The error output: value minus interpolated reference, at the value's time, published
  // once the reference covers that time (0.3 s waits for the 0.4 s reference sample).
  const auto& err = o.topic("eval/error");
  EXPECT_EQ(scalar_values(err), (std::vector<double>{0, 0, -2, -4}));
  EXPECT_EQ(capture_times(err), (std::vector<Time>{ns(0.1), ns(0.2), ns(0.3), ns(0.4)}));
  EXPECT_EQ(delivery_times(err), (std::vector<Time>{ns(0.2), ns(0.2), ns(0.4), ns(0.4)}));
}

TEST(EvalScore, EstimatesAreScoredByValue) {
  const Observed o = run_pipeline(score_pipeline("type: estimate, " + kValue, "type: estimate, " + kReference, "max_gap: 1"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(metrics_of(o).n, 4);
  EXPECT_DOUBLE_EQ(metrics_of(o).rmse_m, std::sqrt(5.0));
}

TEST(EvalScore, WarmupExcludesEarlierValues) {
  const Observed o = run_pipeline(score_pipeline(kValue, kReference, "max_gap: 1, warmup: 0.25"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const EvalMetrics m = metrics_of(o);
  EXPECT_EQ(m.n, 2);
  EXPECT_DOUBLE_EQ(m.rmse_m, std::sqrt((4.0 + 16.0) / 2));
  EXPECT_DOUBLE_EQ(m.max_abs_m, 4.0);
  EXPECT_DOUBLE_EQ(m.rms_truth_m, std::sqrt((25.0 + 64.0) / 2));
  EXPECT_EQ(capture_times(o.topic("eval/error")), (std::vector<Time>{ns(0.3), ns(0.4)}));

  // A value exactly at the warmup time counts.
  const Observed at = run_pipeline(score_pipeline(kValue, kReference, "max_gap: 1, warmup: 0.3"));
  EXPECT_EQ(metrics_of(at).n, 2);
}

TEST(EvalScore, ReferenceGapsLongerThanMaxGapAreNotInterpolated) {
  // Reference at 0, 0.1 and then 0.5: the 0.4 s gap is too long for max_gap 0.2, except
  // for a value that falls exactly on a reference sample.
  const std::string value = "t: [0.05, 0.3, 0.5], value: [1, 1, 1]";
  const std::string reference = "t: [0, 0.1, 0.5], value: [0, 1, 3]";
  const Observed o = run_pipeline(score_pipeline(value, reference, "max_gap: 0.2"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const EvalMetrics m = metrics_of(o);
  EXPECT_EQ(m.n, 2);
  EXPECT_EQ(capture_times(o.topic("eval/error")), (std::vector<Time>{ns(0.05), ns(0.5)}));
  EXPECT_EQ(scalar_values(o.topic("eval/error")), (std::vector<double>{0.5, -2.0}));

  // With a longer max_gap the middle value is scored against the interpolation (2 at 0.3 s).
  const Observed wide = run_pipeline(score_pipeline(value, reference, "max_gap: 0.4"));
  EXPECT_EQ(metrics_of(wide).n, 3);
  EXPECT_EQ(scalar_values(wide.topic("eval/error")), (std::vector<double>{0.5, -1.0, -2.0}));
}

TEST(EvalScore, ValuesBeforeTheFirstReferenceOrAfterTheLastAreNotScored) {
  const Observed o = run_pipeline(
      score_pipeline("t: [0.05, 0.2, 0.9], value: [1, 1, 1]", "t: [0.1, 0.2, 0.3], value: [0, 0, 0]"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(metrics_of(o).n, 1);
  EXPECT_EQ(capture_times(o.topic("eval/error")), (std::vector<Time>{ns(0.2)}));
}

TEST(EvalScore, PredictionsAreComparedAtTheirTargetTime) {
  // Made at 0.1 and 0.2 s for 0.25 and 0.35 s; the reference is 10 t.
  const Observed o = run_pipeline(score_pipeline("type: prediction, t: [0.1, 0.2], t_target: [0.25, 0.35], value: [2, 4]",
                                                 "t: [0, 0.1, 0.2, 0.3, 0.4], value: [0, 1, 2, 3, 4]", "max_gap: 0.1"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const EvalMetrics m = metrics_of(o);
  EXPECT_EQ(m.n, 2);
  EXPECT_EQ(capture_times(o.topic("eval/error")), (std::vector<Time>{ns(0.25), ns(0.35)}));
  const auto err = scalar_values(o.topic("eval/error"));
  ASSERT_EQ(err.size(), 2u);
  EXPECT_NEAR(err[0], 2 - 2.5, 1e-12);
  EXPECT_NEAR(err[1], 4 - 3.5, 1e-12);
  EXPECT_NEAR(m.rms_truth_m, std::sqrt((2.5 * 2.5 + 3.5 * 3.5) / 2), 1e-12);
}

TEST(EvalScore, FieldSelectsTheTruthReference) {
  // test.sequence truth rows: tip_w = v, tip_w_dot = 10 v, ..., base_v = -10 v, base_a = -100 v.
  const std::string value = "t: [0.1, 0.2], value: [0, 0]";
  const std::string reference = "type: truth, t: [0.1, 0.2], value: [1, 2]";
  const std::map<std::string, double> rms = {{"tip_w", 1},   {"tip_w_dot", 10}, {"tip_w_ddot", 100},
                                             {"base_d", 1},  {"base_v", 10},    {"base_a", 100}};
  for (const auto& [field, scale] : rms) {
    const Observed o = run_pipeline(score_pipeline(value, reference, "field: " + field));
    ASSERT_TRUE(o.result.ok) << o.result.error;
    const EvalMetrics m = metrics_of(o);
    EXPECT_EQ(m.n, 2) << field;
    EXPECT_DOUBLE_EQ(m.max_abs_m, 2 * scale) << field;
    EXPECT_DOUBLE_EQ(m.rms_truth_m, scale * std::sqrt(2.5)) << field;
    const double sign = field.rfind("base", 0) == 0 ? 1.0 : -1.0;  // error = 0 - reference
    EXPECT_EQ(scalar_values(o.topic("eval/error")), (std::vector<double>{sign * scale, sign * 2 * scale})) << field;
  }
  EXPECT_THAT(tipcast_test::build_errors(score_pipeline(value, reference, "field: tip_x")), HasSubstr("eval.field"));
}

TEST(EvalScore, MetricsCarryTheUnitOfWhatIsScored) {
  const std::string value = "t: [0.1, 0.2], value: [0, 0]";
  const std::string reference = "type: truth, t: [0.1, 0.2], value: [1, 2]";
  const std::map<std::string, std::string> units = {{"tip_w", "m"},        {"tip_w_dot", "m/s"}, {"tip_w_ddot", "m/s^2"},
                                                    {"base_d", "m"},       {"base_v", "m/s"},    {"base_a", "m/s^2"}};
  for (const auto& [field, unit] : units) {
    const Observed o = run_pipeline(score_pipeline(value, reference, "field: " + field));
    ASSERT_TRUE(o.result.ok) << o.result.error;
    EXPECT_EQ(metrics_of(o).unit, unit) << field;
  }
  // The default field (tip_w) is a displacement; `unit` names any other quantity (a scalar
  // reference has no field).
  const Observed d = run_pipeline(score_pipeline(kValue, kReference, "max_gap: 1"));
  EXPECT_EQ(metrics_of(d).unit, "m");
  const Observed v = run_pipeline(score_pipeline(kValue, kReference, "max_gap: 1, unit: V"));
  EXPECT_EQ(metrics_of(v).unit, "V");
  EXPECT_DOUBLE_EQ(metrics_of(v).rmse_m, std::sqrt(20.0 / 4));  // the value is unchanged
}

TEST(EvalScore, WrongPayloadTypesFailTheRunWithAReason) {
  const Observed o = run_pipeline(score_pipeline("type: truth, t: [0.1], value: [1]", kReference));
  EXPECT_FALSE(o.result.ok);
  EXPECT_THAT(o.result.error, HasSubstr("value input takes scalar, estimate or prediction, got truth"));
  const Observed r = run_pipeline(score_pipeline(kValue, "type: prediction, t: [0.1], value: [1]"));
  EXPECT_FALSE(r.result.ok);
  EXPECT_THAT(r.result.error, HasSubstr("reference input takes scalar, estimate or truth, got prediction"));
}

TEST(EvalScore, AnUnscoredEvalStillReportsMetrics) {
  const Observed o = run_pipeline(score_pipeline(kValue, "t: [], value: []"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const EvalMetrics m = metrics_of(o);
  EXPECT_EQ(m.n, 0);
  EXPECT_EQ(m.rmse_m, 0.0);
  EXPECT_EQ(m.rms_truth_m, 0.0);
}

TEST(EvalScore, RunSummaryCarriesTheMetricsOfEveryEvalNode) {
  using tipcast_test::TempDir;
  TempDir tmp;
  tipcast_test::write_file(tmp / "p.yaml", R"(name: eval-summary
duration: 1
nodes:
  truth: {kind: basic.signal, params: {shape: constant, amplitude: 1, rate: 100}}
  est:   {kind: basic.signal, params: {shape: constant, amplitude: 3, rate: 100}}
  eval_a: {kind: eval.score, inputs: {value: est/out, reference: truth/out}}
  eval_b: {kind: eval.score, params: {warmup: 0.5}, inputs: {value: est/out, reference: truth/out}}
)");
  const auto r = tipcast_test::run_tipcast(
      {"run", (tmp / "p.yaml").string(), "--fast", "--no-server", "--quiet", "--summary-json", (tmp / "s.json").string()},
      {{"TIPCAST_PLUGIN_PATH", ""}});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(tipcast_test::read_file(tmp / "s.json"));
  const auto& a = summary.at("metrics").at("eval_a");
  EXPECT_EQ(a.at("n"), 101);
  EXPECT_DOUBLE_EQ(a.at("rmse_m").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(a.at("max_abs_m").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(a.at("rms_truth_m").get<double>(), 1.0);
  EXPECT_EQ(summary.at("metrics").at("eval_b").at("n"), 51);
  EXPECT_EQ(summary.at("nodes").at("eval_a").at("kind"), "eval.score");
}

}  // namespace

namespace {

using namespace tipcast;

/// eval.prediction_error fed by evaltest.predictions (predictions with chosen variances).
Observed run_with_rows(const std::string& yaml) {
  static const PluginRegistry* registry = [] {
    auto* r = new PluginRegistry();  // leaked: nodes may live until static destruction
    for (const auto& file : {tipcast_test::plugin_dir() / "libtipcast_eval.so",
                             std::filesystem::path(TIPCAST_TESTNODES_PLUGIN_FOR_EVAL),
                             std::filesystem::path(TIPCAST_EVALTEST_PLUGIN)}) {
      if (auto why = r->load(file)) throw std::runtime_error(*why);
    }
    return r;
  }();
  Diagnostics diags;
  PipelineConfig config = parse_pipeline(yaml, "coverage.yaml", {}, diags);
  if (!diags.empty()) throw ConfigurationFailed(diags);
  Graph graph = build_graph(std::move(config), *registry);
  RunOptions options;
  options.clock = ClockMode::fast;
  options.duration = seconds_to_time(graph.config.duration_s);
  return tipcast_test::run_graph(std::move(graph), std::move(options));
}

}  // namespace

// Reference 10 t; predictions for 0.15 .. 0.45 s. Errors 0.1, -0.1, 0.3 (less a rounding), -0.5 against
// 95 % half-widths 1.96 sqrt(var): 0.196 (in), 0.0196 (out), 0.3 (in, at the edge), 0.196 (out).
TEST(EvalScore, Coverage95IsTheShareOfPredictionsInsideTheir95PercentInterval) {
  const double edge = (0.3 / 1.96) * (0.3 / 1.96);
  const std::string yaml =
      "duration: 1\nnodes:\n"
      "  val: {kind: evaltest.predictions, params: {t: [0.05, 0.1, 0.2, 0.3], t_target: [0.15, 0.25, 0.35, 0.45], "
      "value: [1.6, 2.4, 3.8, 4.0], variance: [0.01, 0.0001, " + format_double(edge) + ", 0.01]}}\n"
      "  ref: {kind: test.sequence, params: {t: [0, 0.1, 0.2, 0.3, 0.4, 0.5], value: [0, 1, 2, 3, 4, 5]}}\n"
      "  eval: {kind: eval.prediction_error, params: {max_gap: 1}, inputs: {value: val/out, reference: ref/out}}\n";
  const Observed o = run_with_rows(yaml);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const EvalMetrics m = metrics_of(o);
  ASSERT_EQ(m.n, 4);
  ASSERT_TRUE(m.coverage_95.has_value());
  EXPECT_DOUBLE_EQ(*m.coverage_95, 0.5);
  EXPECT_DOUBLE_EQ(m.skill(), m.rmse_m / m.rms_truth_m);
  EXPECT_NEAR(m.rmse_m, std::sqrt((0.01 + 0.01 + 0.09 + 0.25) / 4), 1e-12);

  // Warmup drops the first two: of the last two, one is inside.
  const Observed late = run_with_rows(
      std::string(yaml).replace(yaml.find("max_gap: 1"), 10, "max_gap: 1, warmup: 0.3"));
  EXPECT_EQ(metrics_of(late).n, 2);
  EXPECT_DOUBLE_EQ(*metrics_of(late).coverage_95, 0.5);
}

TEST(EvalScore, Coverage95OnlyForPredictions) {
  // Scalars and estimates have no interval: no coverage_95 in the metrics (nor in the JSON).
  const Observed s = run_pipeline(score_pipeline(kValue, kReference, "max_gap: 1"));
  ASSERT_TRUE(s.result.ok) << s.result.error;
  EXPECT_FALSE(metrics_of(s).coverage_95.has_value());
  EXPECT_FALSE(s.result.metrics.at("eval").contains("coverage_95")) << s.result.metrics.at("eval").dump();
  const Observed e = run_pipeline(score_pipeline("type: estimate, " + kValue, "type: estimate, " + kReference, "max_gap: 1"));
  EXPECT_FALSE(metrics_of(e).coverage_95.has_value());
  // test.sequence predictions have variance 0: only an exact prediction is inside.
  const Observed p = run_pipeline(score_pipeline("type: prediction, t: [0.1, 0.2], t_target: [0.2, 0.3], value: [2, 4]",
                                                 "t: [0, 0.1, 0.2, 0.3, 0.4], value: [0, 1, 2, 3, 4]", "max_gap: 0.1"));
  ASSERT_TRUE(metrics_of(p).coverage_95.has_value());
  EXPECT_DOUBLE_EQ(*metrics_of(p).coverage_95, 0.5);
  // Nothing scored: no coverage either.
  const Observed none = run_pipeline(score_pipeline("type: prediction, t: [0.1], value: [1]", "t: [], value: []"));
  EXPECT_FALSE(metrics_of(none).coverage_95.has_value());
}
