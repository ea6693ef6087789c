// odometry.encoder and odometry.quadrature as nodes in pipelines: known count sequences from
// test.sequence (including out-of-order samples), and the rig's encoder against its truth.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/pipeline.hpp"
#include "tipcast/sweep.hpp"
#include "tipcast/plugin_registry.hpp"

using namespace tipcast;

namespace {

const PluginRegistry& registry() {
  static const PluginRegistry* r = [] {
    auto* reg = new PluginRegistry();
    for (const char* name : {"odometry", "rig", "eval", "basic"}) {
      const auto file = tipcast_test::plugin_dir() / (std::string("libtipcast_") + name + ".so");
      if (auto why = reg->load(file)) throw std::runtime_error(*why);
    }
    if (auto why = reg->load(TIPCAST_TESTNODES_PLUGIN)) throw std::runtime_error(*why);
    return reg;
  }();
  return *r;
}

tipcast_test::Observed run(const std::string& yaml) {
  Diagnostics diags;
  PipelineConfig config = parse_pipeline(yaml, "test.yaml", {}, diags);
  if (!diags.empty()) throw ConfigurationFailed(diags);
  Graph graph = build_graph(std::move(config), registry());
  RunOptions options;
  options.duration = seconds_to_time(graph.config.duration_s);
  return tipcast_test::run_graph(std::move(graph), std::move(options));
}

const double kMetresPerCount = std::numbers::pi * 0.065 / 2248.8;

}  // namespace

TEST(EncoderNode, PositionAndVelocityFromACountSequenceWithTheSamplesTimes) {
  const auto obs = run(R"(
name: enc
duration: 1
nodes:
  src: {kind: test.sequence, params: {type: count, t: [0.1, 0.2, 0.3, 0.4], t_avail: [0.1, 0.25, 0.3, 0.45], value: [0, 100, 300, 250]}}
  enc: {kind: odometry.encoder, params: {velocity_window: 0}, inputs: {count: src/out}}
)");
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  const auto pos = tipcast_test::scalar_values(obs.topic("enc/position"));
  const auto vel = tipcast_test::scalar_values(obs.topic("enc/velocity"));
  ASSERT_EQ(pos.size(), 4u);
  EXPECT_NEAR(pos[1], 100 * kMetresPerCount, 1e-12);
  EXPECT_NEAR(pos[2], 300 * kMetresPerCount, 1e-12);
  EXPECT_NEAR(pos[3], 250 * kMetresPerCount, 1e-12);
  EXPECT_NEAR(vel[1], 100 * kMetresPerCount / 0.1, 1e-9);
  EXPECT_NEAR(vel[2], 200 * kMetresPerCount / 0.1, 1e-9);
  EXPECT_NEAR(vel[3], -50 * kMetresPerCount / 0.1, 1e-9);
  EXPECT_EQ(tipcast_test::capture_times(obs.topic("enc/position"))[1], tipcast_test::ns(0.2));
  EXPECT_EQ(tipcast_test::delivery_times(obs.topic("enc/velocity"))[3], tipcast_test::ns(0.45));
}

TEST(EncoderNode, OutOfOrderSamplesAreCountedDrops) {
  const auto obs = run(R"(
name: enc
duration: 1
nodes:
  src: {kind: test.sequence, params: {type: count, t: [0.1, 0.2, 0.15, 0.3, 0.25], t_avail: [0.1, 0.2, 0.25, 0.3, 0.3], value: [0, 10, 5, 20, 15]}}
  enc: {kind: odometry.encoder, inputs: {count: src/out}}
)");
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  EXPECT_EQ(obs.topic("enc/position").size(), 3u);
  EXPECT_EQ(obs.node("enc").dropped, 2u);
  EXPECT_NEAR(tipcast_test::scalar_values(obs.topic("enc/position")).back(), 20 * kMetresPerCount, 1e-12);
  int reported = 0;
  for (const auto& e : obs.events) reported += e.find("not later than the previous") != std::string::npos;
  EXPECT_EQ(reported, 1) << "said once";
  EXPECT_EQ(obs.node("enc").warnings, 1u) << "a warning: on the console and in the summary";
}

TEST(EncoderNode, UnwrapsA16BitCounter) {
  const auto obs = run(R"(
name: enc
duration: 1
nodes:
  src: {kind: test.sequence, params: {type: count, t: [0.1, 0.2, 0.3, 0.4], value: [65000, 65500, 464, 65000]}}
  enc: {kind: odometry.encoder, params: {counter_bits: 16}, inputs: {count: src/out}}
)");
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  const auto pos = tipcast_test::scalar_values(obs.topic("enc/position"));
  ASSERT_EQ(pos.size(), 4u);
  EXPECT_NEAR(pos[2], 1000 * kMetresPerCount, 1e-12);
  EXPECT_NEAR(pos[3], 0.0, 1e-12);
}

TEST(QuadratureNode, DecodesRawChannelsIntoTheEncodersCount) {
  // Phases 0 1 2 3 0 1 (forward 5 edges), then 0 3 (back 2), then an illegal jump 3 -> 1, and 7.
  const auto obs = run(R"(
name: quad
duration: 1
nodes:
  src: {kind: test.sequence, params: {type: count, t: [0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10],
                                      value: [0, 1, 3, 2, 0, 1, 0, 2, 1, 7]}}
  quad: {kind: odometry.quadrature, params: {decoding: X4}, inputs: {ab: src/out}}
  enc: {kind: odometry.encoder, params: {counts_per_rev: 8995.2}, inputs: {count: quad/count}}
)");
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  // ab values: bit 0 A, bit 1 B; phases 0:00 1:A 2:AB 3:B -> values 0, 1, 3, 2.
  std::vector<std::int64_t> counts;
  for (const auto& m : obs.topic("quad/count")) counts.push_back(m.as<Count>().count);
  EXPECT_EQ(counts, (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 4, 3}));
  EXPECT_EQ(obs.node("quad").dropped, 2u);  // 2 -> 1 both channels changed; 7 is no channel pair
  EXPECT_NEAR(tipcast_test::scalar_values(obs.topic("enc/position")).back(), 3 * std::numbers::pi * 0.065 / 8995.2, 1e-15);
}

TEST(EncoderNode, FollowsTheRigPlatformAgainstItsTruth) {
  const auto obs = run(R"(
name: enc_rig
duration: 6
seed: 4
nodes:
  rig: {kind: rig.mflm, params: {voltage: 2.68, step_start: 0.5, step_duration: 3}}
  enc: {kind: odometry.encoder, inputs: {count: rig/encoder}}
  pos: {kind: eval.score, params: {field: base_d}, inputs: {value: enc/position, reference: rig/truth}}
  vel: {kind: eval.score, params: {field: base_v, warmup: 0.6}, inputs: {value: enc/velocity, reference: rig/truth}}
)");
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  const EvalMetrics p = eval_metrics_from_json(obs.result.metrics.at("pos"));
  const EvalMetrics v = eval_metrics_from_json(obs.result.metrics.at("vel"));
  EXPECT_GT(p.rms_truth_m, 0.1);
  // The wheel's count is the platform's travel up to lost counts, gear compliance and backlash.
  EXPECT_LT(p.max_abs_m, 0.01) << p.max_abs_m;
  EXPECT_LT(v.rmse_m, 0.1 * v.rms_truth_m) << v.rmse_m;
  // Stopped: the velocity returns to 0 within a second of the last count.
  EXPECT_DOUBLE_EQ(tipcast_test::scalar_values(obs.topic("enc/velocity")).back(), 0.0);
}

TEST(ThesisPipelines, EncoderTestsScoresDisplacementAndVelocity) {
  const auto file = tipcast_test::source_dir() / "pipelines/thesis/encoder_tests.yaml";
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Diagnostics diags;
  PipelineConfig config = parse_pipeline(text, file.string(), {}, diags);
  ASSERT_TRUE(diags.empty()) << diags.str();
  Graph graph = build_graph(std::move(config), registry());
  RunOptions options;
  options.duration = seconds_to_time(graph.config.duration_s);
  const auto obs = tipcast_test::run_graph(std::move(graph), std::move(options));
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  const EvalMetrics p = eval_metrics_from_json(obs.result.metrics.at("eval_position"));
  const EvalMetrics v = eval_metrics_from_json(obs.result.metrics.at("eval_velocity"));
  EXPECT_GT(p.rms_truth_m, 0.2);  // about 100 mm/s for 4 s
  EXPECT_LT(p.max_abs_m, 0.001);
  EXPECT_LT(v.rmse_m, 0.1 * v.rms_truth_m);
}
