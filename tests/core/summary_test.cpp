// tipcast/summary.hpp: the run summary of contract section 3.
#include <gtest/gtest.h>

#include <cmath>

#include "core_helpers.hpp"
#include "tipcast/summary.hpp"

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

  // Every eval node appears in metrics, with the four contract fields.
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

  // The additions beyond the contract.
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
  EXPECT_DOUBLE_EQ(j.at("metrics").at("eval_v").at("rmse_m").get<double>(), 2.0);  // the contract's name, in m/s
}
