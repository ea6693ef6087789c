// tipcast/summary.hpp: the run summary of docs/recording-format.md#run-summary.
#include <gtest/gtest.h>

#include <cmath>

#include "core_helpers.hpp"
#include "tipcast/describe_json.hpp"
#include "tipcast/summary.hpp"
#include "tipcast/param_json.hpp"

using namespace tipcast;
using namespace tipcast_core_test;

namespace {

const char* kScored =
    "name: scored\n"
    "nodes:\n"
    "  truth: {kind: basic.signal, params: {shape: sine, amplitude: 0.01, frequency: 2, rate: 1000}}\n"
    "  guess: {kind: basic.signal, params: {shape: sine, amplitude: 0.011, frequency: 2, rate: 1000}}\n"
    "  eval: {kind: eval.score, inputs: {value: guess/out, reference: truth/out}}\n"
    "  zero: {kind: basic.gain, params: {gain: 0}, inputs: {in: guess/out}}\n"
    "  eval_zero: {kind: eval.score, inputs: {value: zero/out, reference: truth/out}}\n";

}  // namespace

TEST(CoreSummary, JsonHasTheContractFields) {
  Runtime rt(build(kScored), fast(1));
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  const auto j = run_summary_json(rt.graph(), r);

  EXPECT_EQ(j.at("pipeline"), "scored");
  EXPECT_DOUBLE_EQ(j.at("sim_duration_s").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j.at("wall_s").get<double>(), r.wall_s);
  ASSERT_GT(r.wall_s, 0.0);
  EXPECT_DOUBLE_EQ(j.at("realtime_factor").get<double>(), 1.0 / r.wall_s);  // simulated s per wall s

  const auto& nodes = j.at("nodes");
  EXPECT_EQ(nodes.size(), 5u);
  for (const char* name : {"truth", "guess", "eval", "zero", "eval_zero"}) {
    ASSERT_TRUE(nodes.contains(name)) << name;
    const auto& n = nodes.at(name);
    for (const char* field : {"kind", "in", "out", "dropped", "errors", "mean_ns", "p99_ns"}) {
      EXPECT_TRUE(n.contains(field)) << name << "." << field;
    }
    EXPECT_TRUE(n.at("in").is_number_integer());
    EXPECT_TRUE(n.at("mean_ns").is_number());
  }
  EXPECT_EQ(nodes.at("eval").at("kind"), "eval.score");
  EXPECT_EQ(nodes.at("truth").at("out"), 1001);
  EXPECT_EQ(nodes.at("eval").at("in"), 2002);
  EXPECT_EQ(nodes.at("zero").at("dropped"), 0);
  EXPECT_GT(nodes.at("zero").at("mean_ns").get<double>(), 0.0);

  // Every eval node appears in metrics, with the four fields of docs/recording-format.md#metrics.
  const auto& metrics = j.at("metrics");
  EXPECT_EQ(metrics.size(), 2u);
  for (const char* name : {"eval", "eval_zero"}) {
    ASSERT_TRUE(metrics.contains(name)) << name;
    for (const char* field : {"rmse_m", "max_abs_m", "n", "rms_truth_m"}) {
      EXPECT_TRUE(metrics.at(name).contains(field)) << name << "." << field;
    }
  }
  // guess - truth = 0.001 sin: RMSE 0.001/sqrt(2), max 0.001; truth RMS 0.01/sqrt(2).
  const auto& e = metrics.at("eval");
  EXPECT_NEAR(e.at("rmse_m").get<double>(), 0.001 / std::sqrt(2.0), 2e-6);
  EXPECT_NEAR(e.at("max_abs_m").get<double>(), 0.001, 1e-6);
  EXPECT_NEAR(e.at("rms_truth_m").get<double>(), 0.01 / std::sqrt(2.0), 2e-5);
  EXPECT_EQ(e.at("n"), 1001);
  // A predictor that always says "no deflection" scores its RMSE equal to rms_truth_m.
  const auto& z = metrics.at("eval_zero");
  EXPECT_DOUBLE_EQ(z.at("rmse_m").get<double>(), z.at("rms_truth_m").get<double>());

  // The keys added after the first six (docs/recording-format.md#run-summary lists them all).
  EXPECT_EQ(j.at("ok"), true);
  EXPECT_EQ(j.at("error"), "");
  EXPECT_EQ(j.at("interrupted"), false);
  EXPECT_TRUE(j.contains("max_lateness_s"));
  EXPECT_TRUE(j.contains("mean_lateness_s"));
}

TEST(CoreSummary, FailedRunIsSummarised) {
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal}\n"
                   "  probe: {kind: basic.probe, params: {throw_at: 1}, inputs: {in: sig/out}}\n"),
             fast(1));
  const RunResult r = rt.run();
  const auto j = run_summary_json(rt.graph(), r);
  EXPECT_EQ(j.at("ok"), false);
  EXPECT_NE(j.at("error").get<std::string>().find("node 'probe'"), std::string::npos);
  EXPECT_EQ(j.at("nodes").at("probe").at("errors"), 1);
  EXPECT_EQ(j.at("metrics").size(), 0u);
  EXPECT_TRUE(j.at("metrics").is_object());
  EXPECT_EQ(j.at("pipeline"), "test");  // the file's stem when there is no `name:`
}

TEST(CoreSummary, ZeroWallTimeGivesZeroFactor) {
  RunResult r;
  r.sim_end = kNanosPerSecond;
  r.wall_s = 0.0;
  Graph g;
  g.config.name = "x";
  const auto j = run_summary_json(g, r);
  EXPECT_EQ(j.at("realtime_factor"), 0.0);
  EXPECT_TRUE(j.at("nodes").is_object());
  EXPECT_EQ(j.at("sim_duration_s"), 1.0);
}

TEST(CoreSummary, MetricsCarryTheirUnit) {
  Runtime rt(build("name: units\n"
                   "nodes:\n"
                   "  truth: {kind: basic.signal, params: {shape: constant, amplitude: 1, rate: 100}}\n"
                   "  est: {kind: basic.signal, params: {shape: constant, amplitude: 3, rate: 100}}\n"
                   "  eval_d: {kind: eval.score, inputs: {value: est/out, reference: truth/out}}\n"
                   "  eval_v: {kind: eval.score, params: {unit: m/s}, inputs: {value: est/out, reference: truth/out}}\n"),
             fast(1));
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  const auto j = run_summary_json(rt.graph(), r);
  EXPECT_EQ(j.at("metrics").at("eval_d").at("unit"), "m");
  EXPECT_EQ(j.at("metrics").at("eval_v").at("unit"), "m/s");
  EXPECT_DOUBLE_EQ(j.at("metrics").at("eval_v").at("rmse_m").get<double>(), 2.0);  // the documented name, in m/s
}

// One JSON form of a node's counters (tipcast/describe_json.hpp), the summary's and the
// server's /api/graph's: every NodeStats field a consumer reads, with its value.
TEST(CoreDescribeJson, NodeStatsCarryEveryCounter) {
  NodeStats s;
  s.name = "n";
  s.kind = "basic.gain";
  s.in = 1;
  s.out = 2;
  s.dropped = 3;
  s.rejected_nonfinite = 4;
  s.errors = 5;
  s.wakeups = 6;
  s.mean_ns = 7.5;
  s.p99_ns = 8.5;
  s.warnings = 9;
  EXPECT_EQ(node_stats_to_json(s), nlohmann::json::parse(R"({"kind": "basic.gain", "in": 1, "out": 2, "dropped": 3,
      "rejected_nonfinite": 4, "errors": 5, "wakeups": 6, "mean_ns": 7.5, "p99_ns": 8.5, "warnings": 9})"));
}

TEST(CoreDescribeJson, TheSummaryNodesAreTheSharedStatsJson) {
  Runtime rt(build(kScored), fast(1));
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  const auto j = run_summary_json(rt.graph(), r);
  ASSERT_EQ(j.at("nodes").size(), r.nodes.size());
  for (const NodeStats& s : r.nodes) EXPECT_EQ(j.at("nodes").at(s.name), node_stats_to_json(s)) << s.name;
}

// One JSON form of a parameter's schema, the `plugins --json` listing's and the server's:
// bounds as numbers or null, the struct group, the path flag.
TEST(CoreDescribeJson, ParamSpecCarriesTheWholeSchema) {
  ParamSpec p;
  p.name = "step";
  p.type = ParamType::number;
  p.default_value = 2e-3;
  p.min = 1e-4;
  p.unit = "s";
  p.description = "filter step";
  p.runtime = true;
  p.group = "modal filter";
  EXPECT_EQ(param_spec_to_json(p), nlohmann::json::parse(R"({"name": "step", "type": "double", "default": 0.002,
      "min": 0.0001, "max": null, "choices": [], "unit": "s", "runtime": true, "required": false, "path": false,
      "group": "modal filter", "description": "filter step"})"));

  ParamSpec dir;
  dir.name = "dir";
  dir.type = ParamType::string;
  dir.default_value = std::string("rec");
  dir.path = true;
  dir.required = true;
  dir.choices = {"a", "b"};
  const auto j = param_spec_to_json(dir);
  EXPECT_EQ(j.at("type"), "string");
  EXPECT_EQ(j.at("default"), "rec");
  EXPECT_TRUE(j.at("min").is_null());
  EXPECT_EQ(j.at("path"), true);
  EXPECT_EQ(j.at("required"), true);
  EXPECT_EQ(j.at("group"), "");
  EXPECT_EQ(j.at("choices"), nlohmann::json::parse(R"(["a", "b"])"));
}

TEST(CoreDescribeJson, EveryParameterOfARealNodeKind) {
  const Graph g = build(kScored);
  const GraphNode& gain = g.nodes[g.find_node("zero")];
  ASSERT_FALSE(gain.spec.params().empty());
  for (const ParamSpec& p : gain.spec.params()) {
    const auto j = param_spec_to_json(p);
    EXPECT_EQ(j.at("name"), p.name);
    EXPECT_EQ(j.at("type"), std::string(param_type_name(p.type)));
    EXPECT_EQ(j.at("default"), param_value_to_json(p.default_value));
    EXPECT_EQ(j.at("group"), p.group);
  }
}
