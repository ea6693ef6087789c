// vision.led_tracker and vision.ceiling_marker as nodes: what they publish, with which
// timestamps, what they count; driven directly (bad frames no real source sends) and in
// pipelines on the simulated rigs (rig.beam_bench, rig.mflm) scored by eval.score.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <fstream>
#include <iterator>

#include "harness.hpp"
#include "kinds.hpp"
#include "node_driver.hpp"
#include "test_support.hpp"
#include "tipcast/pipeline.hpp"
#include "tipcast/sweep.hpp"
#include "tipcast/sdk/image.hpp"
#include "tipcast/plugin_registry.hpp"

using namespace tipcast;
using tipcast_test::NodeDriver;

namespace {

Message frame_message(cv::Mat mat, double t, double t_avail) {
  Message m;
  m.t = seconds_to_time(t);
  m.t_avail = seconds_to_time(t_avail);
  m.payload = make_image(std::move(mat));
  return m;
}

cv::Mat led_frame(double column, std::uint64_t seed) {
  cv::Mat f(64, 430, CV_32F, cv::Scalar(12));
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 430; ++c) {
      const double d2 = ((c - column) * (c - column) + (r - 32.0) * (r - 32.0)) / 4.0;
      f.at<float>(r, c) += static_cast<float>(220 * std::exp(-0.5 * d2));
    }
  }
  cv::Mat noise(64, 430, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0, 2);
  f += noise;
  cv::Mat out;
  f.convertTo(out, CV_8U);
  return out;
}

/// The plugins of this build the rig pipelines need, loaded once.
const PluginRegistry& rig_registry() {
  static const PluginRegistry* r = [] {
    auto* reg = new PluginRegistry();
    for (const char* name : {"rig", "vision", "eval", "basic"}) {
      const auto file = tipcast_test::plugin_dir() / (std::string("libtipcast_") + name + ".so");
      if (auto why = reg->load(file)) throw std::runtime_error(*why);
    }
    return reg;
  }();
  return *r;
}

tipcast_test::Observed run_rig_pipeline(const std::string& yaml) {
  Diagnostics diags;
  PipelineConfig config = parse_pipeline(yaml, "test.yaml", {}, diags);
  if (!diags.empty()) throw ConfigurationFailed(diags);
  Graph graph = build_graph(std::move(config), rig_registry());
  RunOptions options;
  options.duration = seconds_to_time(graph.config.duration_s);
  return tipcast_test::run_graph(std::move(graph), std::move(options));
}

}  // namespace

TEST(LedTrackerNode, PublishesTheDeflectionWithTheFramesTimes) {
  NodeDriver node(vision::led_tracker_kind());
  node.configure();
  const auto out = node.deliver(frame_message(led_frame(189.98, 1), 1.25, 1.347));
  ASSERT_EQ(node.scalars("deflection").size(), 1u);
  EXPECT_NEAR(node.scalars("deflection")[0], (215.0 - 189.98) / 2602.0, 0.05 / 2602.0);
  EXPECT_NEAR(node.scalars("column")[0], 189.98, 0.05);
  EXPECT_EQ(node.scalars("found"), std::vector<double>{1.0});
  for (const auto& p : out) {
    EXPECT_EQ(p.t, seconds_to_time(1.25));
    EXPECT_EQ(p.t_avail, seconds_to_time(1.347));
  }
  EXPECT_EQ(node.ctx.drops, 0u);
}

TEST(LedTrackerNode, AFrameWithoutASpotIsACountedMissWithNoMeasurement) {
  NodeDriver node(vision::led_tracker_kind());
  node.configure();
  cv::Mat dark(64, 430, CV_8U, cv::Scalar(12));
  node.deliver(frame_message(dark, 0.5, 0.6));
  EXPECT_TRUE(node.scalars("deflection").empty());
  EXPECT_TRUE(node.scalars("column").empty());
  EXPECT_EQ(node.scalars("found"), std::vector<double>{0.0});
  EXPECT_EQ(node.ctx.drops, 1u);
}

TEST(LedTrackerNode, BadFramesAreCountedDropsWithOneEvent) {
  NodeDriver node(vision::led_tracker_kind());
  node.configure();
  EXPECT_TRUE(node.deliver(frame_message(cv::Mat(), 0.1, 0.2)).empty());
  EXPECT_TRUE(node.deliver(frame_message(cv::Mat(64, 430, CV_8UC3, cv::Scalar::all(50)), 0.2, 0.3)).empty());
  EXPECT_TRUE(node.deliver(frame_message(cv::Mat(64, 430, CV_16U, cv::Scalar(50)), 0.3, 0.4)).empty());
  EXPECT_EQ(node.ctx.drops, 3u);
  ASSERT_EQ(node.ctx.events.size(), 1u);
  EXPECT_NE(node.ctx.events[0].find("8-bit single-channel"), std::string::npos);
  // and it still measures the next good frame
  node.deliver(frame_message(led_frame(215.0, 2), 0.4, 0.5));
  ASSERT_EQ(node.scalars("deflection").size(), 1u);
  EXPECT_NEAR(node.scalars("deflection")[0], 0.0, 0.05 / 2602.0);
  node.finish();
  EXPECT_NE(node.ctx.events.back().find("3 bad frames"), std::string::npos) << node.ctx.events.back();
}

TEST(LedTrackerNode, LearnsXRestFromAStillRunBeforePublishingDeflections) {
  NodeDriver node(vision::led_tracker_kind());
  node.set("learn_rest", true).set("rest_frames", std::int64_t{10}).set("x_rest", 0.0);
  node.configure();
  for (int i = 0; i < 9; ++i) node.deliver(frame_message(led_frame(301.4, 10 + i), i / 60.0, i / 60.0 + 0.1));
  EXPECT_TRUE(node.scalars("deflection").empty());
  EXPECT_EQ(node.scalars("column").size(), 9u);
  node.deliver(frame_message(led_frame(301.4, 30), 9 / 60.0, 9 / 60.0 + 0.1));
  ASSERT_EQ(node.scalars("deflection").size(), 1u);
  EXPECT_NEAR(node.scalars("deflection")[0], 0.0, 0.05 / 2602.0);
  ASSERT_FALSE(node.ctx.events.empty());
  EXPECT_NE(node.ctx.events[0].find("learned x_rest = 301.4"), std::string::npos) << node.ctx.events[0];
  node.deliver(frame_message(led_frame(301.4 - 26.02, 40), 10 / 60.0, 10 / 60.0 + 0.1));
  EXPECT_NEAR(node.scalars("deflection").back(), 0.01, 0.05 / 2602.0);  // 1 cm
}

TEST(LedTrackerNode, RejectsParametersThatCannotWork) {
  NodeDriver node(vision::led_tracker_kind());
  node.set("roi_height", std::int64_t{10});  // lower than the 15 px opening square
  EXPECT_THROW(node.configure(), ConfigError);
}

TEST(LedTrackerNode, TracksTheBeamBenchsRingDownAgainstTheTruth) {
  const auto obs = run_rig_pipeline(R"(
name: led_bench
duration: 4
seed: 3
nodes:
  bench: {kind: rig.beam_bench, params: {initial_deflection: 0.04}}
  led: {kind: vision.led_tracker, inputs: {image: bench/camera}}
  score: {kind: eval.score, inputs: {value: led/deflection, reference: bench/truth}}
)");
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  const auto& frames = obs.topic("bench/camera");
  const auto& w = obs.topic("led/deflection");
  ASSERT_GT(frames.size(), 200u);
  // Every frame gives a fix (the rig drops frames before publishing them, not spots).
  EXPECT_EQ(w.size(), frames.size());
  EXPECT_EQ(obs.node("led").dropped, 0u);
  for (std::size_t i = 0; i < w.size(); ++i) {
    EXPECT_EQ(w[i].t, frames[i].t);
    EXPECT_EQ(w[i].t_avail, frames[i].t_avail);
  }
  const EvalMetrics m = eval_metrics_from_json(obs.result.metrics.at("score"));
  EXPECT_GT(m.rms_truth_m, 0.01);
  // 16 ms of blur on a 4 cm ring-down: within a third of a millimetre of the truth at mid-exposure.
  EXPECT_LT(m.rmse_m, 0.0003) << m.rmse_m;
  EXPECT_LT(m.max_abs_m, 0.0012) << m.max_abs_m;
}

TEST(CeilingMarkerNode, BadFramesAndMissesAreCountedAndTheMarkerIsFound) {
  NodeDriver node(vision::ceiling_marker_kind());
  node.configure();
  EXPECT_TRUE(node.deliver(frame_message(cv::Mat(), 0.1, 0.15)).empty());
  EXPECT_TRUE(node.deliver(frame_message(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(180)), 0.2, 0.25)).empty());
  node.deliver(frame_message(cv::Mat(480, 640, CV_8U, cv::Scalar(180)), 0.3, 0.35));  // bare ceiling
  EXPECT_EQ(node.ctx.drops, 3u);
  EXPECT_EQ(node.scalars("found"), std::vector<double>{0.0});
  cv::Mat ceiling(480, 640, CV_8U, cv::Scalar(180));
  cv::rectangle(ceiling, cv::Rect(300, 230, 11, 11), cv::Scalar(15), cv::FILLED);  // centre (305, 235)
  const auto out = node.deliver(frame_message(ceiling, 0.4, 0.45));
  ASSERT_EQ(node.scalars("position").size(), 1u);
  EXPECT_NEAR(node.scalars("column")[0], 305.0, 0.01);
  EXPECT_NEAR(node.scalars("position")[0], -(305.0 - 319.5) * 2.4 / 554.3, 1e-4);
  EXPECT_NEAR(node.scalars("lateral")[0], -(235.0 - 239.5) * 2.4 / 554.3, 1e-4);
  for (const auto& p : out) EXPECT_EQ(p.t_avail, seconds_to_time(0.45));
}

TEST(CeilingMarkerNode, ANonMonotonicTableIsAConfigurationError) {
  NodeDriver node(vision::ceiling_marker_kind());
  node.set("table_columns", std::vector<double>{330.0, 320.0, 325.0});
  EXPECT_THROW(node.configure(), ConfigError);
}

TEST(CeilingMarkerNode, LocalisesTheSlowPlatformOfRigMflm) {
  // 0.67 V: the platform creeps, the marker stays recognisable while in view.
  const auto obs = run_rig_pipeline(R"(
name: webcam
duration: 6
seed: 2
nodes:
  rig: {kind: rig.mflm, params: {voltage: 0.67, step_start: 0.5}}
  marker: {kind: vision.ceiling_marker, inputs: {image: rig/webcam}}
  score: {kind: eval.score, params: {field: base_d}, inputs: {value: marker/position, reference: rig/truth}}
)");
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  const auto& frames = obs.topic("rig/webcam");
  const auto& pos = obs.topic("marker/position");
  ASSERT_GT(frames.size(), 150u);
  EXPECT_GT(pos.size(), frames.size() * 9 / 10);
  const EvalMetrics m = eval_metrics_from_json(obs.result.metrics.at("score"));
  EXPECT_LT(m.max_abs_m, 0.01) << m.max_abs_m;
}

namespace {
tipcast_test::Observed run_thesis_pipeline(const std::string& name, double seconds) {
  const auto file = tipcast_test::source_dir() / "pipelines/thesis" / name;
  std::ifstream in(file);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  Diagnostics diags;
  PipelineConfig config = parse_pipeline(text, file.string(), {}, diags);
  if (!diags.empty()) throw ConfigurationFailed(diags);
  Graph graph = build_graph(std::move(config), rig_registry());
  RunOptions options;
  options.duration = seconds_to_time(seconds);
  return tipcast_test::run_graph(std::move(graph), std::move(options));
}
}  // namespace

TEST(ThesisPipelines, CameraTrackingScoresTheTrackerAndTheLag) {
  const auto obs = run_thesis_pipeline("camera_tracking.yaml", 3);
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  const EvalMetrics led = eval_metrics_from_json(obs.result.metrics.at("eval_led"));
  const EvalMetrics held = eval_metrics_from_json(obs.result.metrics.at("eval_held"));
  EXPECT_GT(led.n, 150);
  EXPECT_LT(led.rmse_m, 0.0002);
  // Taking each measurement as true on arrival costs far more than the tracker's error.
  EXPECT_GT(held.rmse_m, 50 * led.rmse_m);
}

TEST(ThesisPipelines, WebcamLocalizationsTaughtTableBeatsThePixelGain) {
  const auto obs = run_thesis_pipeline("webcam_localization.yaml", 8);
  ASSERT_TRUE(obs.result.ok) << obs.result.error;
  const EvalMetrics gain = eval_metrics_from_json(obs.result.metrics.at("eval_gain"));
  const EvalMetrics table = eval_metrics_from_json(obs.result.metrics.at("eval_table"));
  ASSERT_GT(table.n, 150);
  EXPECT_GT(gain.max_abs_m, 0.025);  // the lens distortion off-axis (section 4.2.1)
  EXPECT_LT(table.max_abs_m, 0.003);
  EXPECT_LE(eval_metrics_from_json(obs.result.metrics.at("eval_strict")).n, table.n);
}

// Issue 16, item 4: a tracker that publishes no deflection says why, once.
TEST(LedTrackerNode, SaysOnceWhenTheRestColumnIsNotLearnedInTime) {
  NodeDriver node(vision::led_tracker_kind());
  node.set("learn_rest", true).set("rest_timeout", 1.0);
  node.configure();
  // The LED swings 4 px either way for 2 s at 60 fps: never still within 0.5 px.
  for (int i = 0; i < 120; ++i) {
    const double t = i / 60.0;
    node.deliver(frame_message(led_frame(215.0 + 4.0 * std::sin(2 * M_PI * 3 * t), 100 + i), t, t + 0.1));
  }
  EXPECT_TRUE(node.scalars("deflection").empty());
  EXPECT_EQ(node.scalars("column").size(), 120u);
  ASSERT_EQ(node.ctx.warnings.size(), 1u);
  EXPECT_EQ(node.ctx.warnings[0].rfind("rest column not learned after 1 s: the LED never stood still (30 fixes in a row within 0.5 px)", 0), 0u)
      << node.ctx.warnings[0];
  EXPECT_NE(node.ctx.warnings[0].find("set x_rest"), std::string::npos);
  node.finish();
  EXPECT_EQ(node.ctx.warnings.size(), 1u) << "not said again at the end";
}

TEST(LedTrackerNode, SaysNothingWhenTheRestColumnIsLearned) {
  NodeDriver node(vision::led_tracker_kind());
  node.set("learn_rest", true).set("rest_timeout", 1.0).set("rest_frames", std::int64_t{10});
  node.configure();
  for (int i = 0; i < 90; ++i) node.deliver(frame_message(led_frame(240.0, 300 + i), i / 60.0, i / 60.0 + 0.1));
  node.finish();
  EXPECT_EQ(node.scalars("deflection").size(), 81u);
  EXPECT_TRUE(node.ctx.warnings.empty());
}

TEST(LedTrackerNode, SaysOnceWhenTheLedIsNotFoundForLong) {
  NodeDriver node(vision::led_tracker_kind());
  node.configure();
  const cv::Mat dark(64, 430, CV_8U, cv::Scalar(12));
  node.deliver(frame_message(led_frame(215.0, 7), 0.0, 0.1));
  for (int i = 1; i <= 120; ++i) node.deliver(frame_message(dark, i / 60.0, i / 60.0 + 0.1));  // 2 s without the LED
  EXPECT_EQ(node.ctx.drops, 120u);
  ASSERT_EQ(node.ctx.warnings.size(), 1u);
  EXPECT_EQ(node.ctx.warnings[0].rfind("LED not found for 1 s: no spot in the frames", 0), 0u) << node.ctx.warnings[0];
  // Found again, then lost again: the same text once more (the runtime counts the repeat).
  node.deliver(frame_message(led_frame(215.0, 8), 2.1, 2.2));
  for (int i = 1; i <= 70; ++i) node.deliver(frame_message(dark, 2.1 + i / 60.0, 2.2 + i / 60.0));
  ASSERT_EQ(node.ctx.warnings.size(), 2u);
  EXPECT_EQ(node.ctx.warnings[1], node.ctx.warnings[0]);
}

TEST(LedTrackerNode, ARunWithoutASingleFixIsSaidAtItsEnd) {
  NodeDriver node(vision::led_tracker_kind());
  node.configure();
  const cv::Mat dark(64, 430, CV_8U, cv::Scalar(12));
  for (int i = 0; i < 30; ++i) node.deliver(frame_message(dark, i / 60.0, i / 60.0 + 0.1));  // 0.5 s: not yet "long"
  EXPECT_TRUE(node.ctx.warnings.empty());
  node.finish();
  ASSERT_EQ(node.ctx.warnings.size(), 1u);
  EXPECT_EQ(node.ctx.warnings[0].rfind("LED not found in any frame of the run: no spot", 0), 0u) << node.ctx.warnings[0];
}

TEST(CeilingMarkerNode, SaysOnceWhenTheMarkerIsNotFoundForLong) {
  NodeDriver node(vision::ceiling_marker_kind());
  node.configure();
  const cv::Mat bare(480, 640, CV_8U, cv::Scalar(180));
  for (int i = 0; i < 30; ++i) node.deliver(frame_message(bare, i * 0.1, i * 0.1 + 0.05));  // 3 s, no marker
  EXPECT_EQ(node.ctx.drops, 30u);
  ASSERT_EQ(node.ctx.warnings.size(), 1u);
  EXPECT_EQ(node.ctx.warnings[0].rfind("marker not found for 2 s: no recognisable marker", 0), 0u) << node.ctx.warnings[0];
  node.finish();
  EXPECT_EQ(node.ctx.warnings.size(), 1u);
}
