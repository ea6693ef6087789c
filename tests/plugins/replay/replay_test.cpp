// replay.recording on hand-written recordings (docs/recording-format.md) and on recordings the
// binary made.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <filesystem>

#include <opencv2/core.hpp>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/recording.hpp"
#include "tipcast/sdk/image.hpp"

namespace {

using namespace tipcast;
using tipcast_test::capture_times;
using tipcast_test::delivery_times;
using tipcast_test::ns;
using tipcast_test::Observed;
using tipcast_test::scalar_values;
using tipcast_test::TempDir;
using tipcast_test::write_file;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

/// Writes meta.yaml listing `topics` as (topic, type, file) and nothing else.
void write_meta(const fs::path& dir, const std::vector<std::array<std::string, 3>>& topics) {
  std::string meta = "format: tipcast-recording/1\npipeline: hand\nseed: 1\ntopics:\n";
  for (const auto& [topic, type, file] : topics) {
    meta.append("  - {topic: ").append(topic).append(", type: ").append(type).append(", file: ").append(file).append("}\n");
  }
  write_file(dir / "meta.yaml", meta);
}

/// A pipeline file in `dir` whose replay node reads `params`, plus extra node lines.
fs::path write_pipeline(const fs::path& dir, const std::string& replay_params, const std::string& extra = "",
                        double duration = 1.0) {
  const fs::path file = dir / "p.yaml";
  write_file(file, "duration: " + std::to_string(duration) + "\nnodes:\n  replay: {kind: replay.recording, params: {" +
                       replay_params + "}}\n" + extra);
  return file;
}

Observed run_file(const fs::path& file, const tipcast_test::Hook& hook = {}) {
  return tipcast_test::run_pipeline(tipcast_test::read_file(file), hook, file.string());
}

bool contains(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines) {
    if (l.find(part) != std::string::npos) return true;
  }
  return false;
}

/// rig/voltage (scalar), rig/accel (vector3) and rig/camera (image, t_avail 30 ms after t),
/// written with the recorder so the frames are real PNG files.
void write_rig_recording(const fs::path& dir) {
  RecordingMeta meta;
  meta.pipeline = "rig";
  meta.seed = 7;
  meta.topics = {{"rig/voltage", MessageType::scalar, ""},
                 {"rig/accel", MessageType::vector3, ""},
                 {"rig/camera", MessageType::image, ""},
                 {"runtime/events", MessageType::event, ""}};
  RecordingWriter w(dir.string(), meta);
  const auto msg = [](double t, Payload p, double t_avail = -1) {
    Message m;
    m.t = ns(t);
    m.t_avail = t_avail < 0 ? m.t : ns(t_avail);
    m.payload = std::move(p);
    return m;
  };
  for (int k = 0; k < 5; ++k) {
    const double t = 0.1 * k;
    w.write(0, msg(t, Scalar{2.68 + k}));
    w.write(1, msg(t + 0.01, Vector3{1.0 * k, 2.0 * k, 3.0 * k}));
    w.write(2, msg(t + 0.02, make_image(cv::Mat(3, 4, CV_8UC1, cv::Scalar(10 + k))), t + 0.05));
  }
  w.write(3, msg(0.2, make_event("param x.y = 1")));
  w.close();
}

TEST(ReplayRecording, RepublishesEveryTopicUnderItsOriginalNameAtItsDeliveryTime) {
  TempDir tmp;
  write_rig_recording(tmp / "rec");
  const fs::path file = write_pipeline(tmp.path(), "dir: rec",
                                       "  g: {kind: basic.gain, params: {gain: 10}, inputs: {in: rig/voltage}}\n");
  const Graph graph = tipcast_test::build_pipeline(tipcast_test::read_file(file), file.string());
  for (const char* topic : {"rig/voltage", "rig/accel", "rig/camera"}) {
    const int i = graph.find_topic(topic);
    ASSERT_GE(i, 0) << topic;
    EXPECT_EQ(graph.nodes[graph.topics[i].producer].name, "replay");
  }
  // The recorded run's own event topic is not replayed: this run has its own.
  EXPECT_EQ(graph.topics[graph.find_topic(kEventsTopic)].producer, -1);

  std::vector<std::pair<Time, Time>> now_vs_avail;
  const Observed o = run_file(file, [&](Runtime& rt, const Topic& topic, const Message& m) {
    if (topic.name.rfind("rig/", 0) == 0) now_vs_avail.emplace_back(rt.now(), m.t_avail);
  });
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(scalar_values(o.topic("rig/voltage")), (std::vector<double>{2.68, 3.68, 4.68, 5.68, 6.68}));
  std::vector<double> tenfold;
  for (int k = 0; k < 5; ++k) tenfold.push_back(10 * (2.68 + k));
  EXPECT_EQ(scalar_values(o.topic("g/out")), tenfold);
  const auto& accel = o.topic("rig/accel");
  ASSERT_EQ(accel.size(), 5u);
  EXPECT_EQ(accel[4].t, ns(0.41));
  EXPECT_EQ(accel[4].as<Vector3>().z, 12.0);
  const auto& camera = o.topic("rig/camera");
  ASSERT_EQ(camera.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(camera[k].t, ns(0.1 * k + 0.02));
    EXPECT_EQ(camera[k].t_avail, ns(0.1 * k + 0.05));
    const cv::Mat& mat = camera[k].as<Image>().mat();
    ASSERT_EQ(mat.rows, 3);
    ASSERT_EQ(mat.cols, 4);
    EXPECT_EQ(mat.at<std::uint8_t>(2, 3), 10 + k);
  }
  // Each message arrives when it reached the computer, images after their capture.
  ASSERT_EQ(now_vs_avail.size(), 15u);
  for (const auto& [now, avail] : now_vs_avail) EXPECT_EQ(now, avail);
  EXPECT_EQ(o.node("replay").out, 15u);
  EXPECT_EQ(o.node("replay").dropped, 0u);
}

TEST(ReplayRecording, TopicsFilterChoosesWhatIsReplayed) {
  TempDir tmp;
  write_rig_recording(tmp / "rec");
  const fs::path file = write_pipeline(tmp.path(), "dir: rec, topics: [rig/accel]");
  const Observed o = run_file(file);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.topic("rig/accel").size(), 5u);
  EXPECT_TRUE(o.topic("rig/voltage").empty());
  EXPECT_TRUE(o.topic("rig/camera").empty());

  const std::string missing = "dir: rec, topics: [rig/accel, rig/gyro]";
  const fs::path bad = write_pipeline(tmp.path(), missing);
  const std::string errors = tipcast_test::build_errors(tipcast_test::read_file(bad), bad.string());
  EXPECT_THAT(errors, HasSubstr(bad.string() + ":3:"));
  EXPECT_THAT(errors, HasSubstr("error: node 'replay': recording " + (tmp / "rec").string() + " has no topic 'rig/gyro'"));
}

TEST(ReplayRecording, SpeedSetsTheRealtimePace) {
  TempDir tmp;
  write_rig_recording(tmp / "rec");
  const fs::path file = write_pipeline(tmp.path(), "dir: rec, speed: 10");
  Graph graph = tipcast_test::build_pipeline(tipcast_test::read_file(file), file.string());
  EXPECT_EQ(graph.realtime_speed, 10.0);
  RunOptions options;
  options.clock = ClockMode::realtime;
  options.duration = ns(1.0);
  options.realtime_speed = graph.realtime_speed;
  const Observed o = tipcast_test::run_graph(std::move(graph), options);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.topic("rig/camera").size(), 5u);
  // The last delivery is at 0.45 s simulated, 45 ms of wall time at ten times real time.
  EXPECT_GE(o.result.wall_s, 0.045);
  EXPECT_LT(o.result.wall_s, 0.9);

  EXPECT_EQ(tipcast_test::build_pipeline(tipcast_test::read_file(write_pipeline(tmp.path(), "dir: rec")),
                                         (tmp / "p.yaml").string())
                .realtime_speed,
            1.0);
  EXPECT_THAT(tipcast_test::build_errors(tipcast_test::read_file(write_pipeline(tmp.path(), "dir: rec, speed: 0")),
                                         (tmp / "p.yaml").string()),
              HasSubstr("replay.speed"));
}

TEST(ReplayRecording, OutOfOrderRowsAreDroppedCountedAndReported) {
  TempDir tmp;
  write_meta(tmp / "rec", {{"rig/voltage", "scalar", "rig.voltage.csv"}, {"rig/camera", "image", "rig.camera.csv"}});
  write_file(tmp / "rec" / "rig.voltage.csv", "t,value\n0.1,1\n0.2,2\n0.15,3\n0.3,4\n0.25,5\n0.3,6\n");
  // Image rows whose capture times go back but whose delivery times do not are kept.
  RecordingMeta frames_meta;
  frames_meta.topics = {{"f", MessageType::image, "f.csv"}};
  {
    RecordingWriter frames((tmp / "frames").string(), frames_meta);
    Message m;
    m.payload = make_image(cv::Mat(2, 2, CV_8UC1, cv::Scalar(1)));
    frames.write(0, m);
  }
  fs::copy(tmp / "frames" / "f", tmp / "rec" / "f", fs::copy_options::recursive);
  write_file(tmp / "rec" / "rig.camera.csv", "t,t_avail,file\n0.2,0.3,f/000000.png\n0.1,0.4,f/000000.png\n");

  const Observed o = run_file(write_pipeline(tmp.path(), "dir: rec"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(scalar_values(o.topic("rig/voltage")), (std::vector<double>{1, 2, 4, 6}));
  EXPECT_EQ(capture_times(o.topic("rig/camera")), (std::vector<Time>{ns(0.2), ns(0.1)}));
  EXPECT_EQ(o.node("replay").dropped, 2u);
  EXPECT_TRUE(contains(o.events, "replay: topic rig/voltage: row at t=0.150000000 is out of order and was dropped (1 so far)"));
  EXPECT_TRUE(contains(o.events, "replay: topic rig/voltage: row at t=0.250000000 is out of order and was dropped (2 so far)"));
}

TEST(ReplayRecording, MissingDirectoryIsAConfigurationErrorAtTheDirParameter) {
  TempDir tmp;
  const fs::path file = write_pipeline(tmp.path(), "dir: no-such-recording");
  const std::string line = "  replay: {kind: replay.recording, params: {dir: no-such-recording}}";
  const std::string expected = file.string() + ":3:" + std::to_string(line.find("no-such") + 1) +
                               ": error: node 'replay': " + (tmp / "no-such-recording" / "meta.yaml").string() +
                               ": no recording here (meta.yaml not found)";
  EXPECT_EQ(tipcast_test::build_errors(tipcast_test::read_file(file), file.string()), expected + "\n");

  // The binary says the same, exits 2 and starts nothing.
  const auto r = tipcast_test::run_tipcast({"run", file.string(), "--fast", "--no-server", "--record", (tmp / "out").string()},
                                           {{"TIPCAST_PLUGIN_PATH", ""}});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, expected + "\n");
  EXPECT_FALSE(fs::exists(tmp / "out"));

  // `dir` is required.
  const fs::path none = tmp / "none.yaml";
  write_file(none, "nodes:\n  replay: {kind: replay.recording}\n");
  EXPECT_THAT(tipcast_test::build_errors(tipcast_test::read_file(none), none.string()),
              HasSubstr("node 'replay' (replay.recording) needs parameter 'dir'"));
}

TEST(ReplayRecording, RelativeDirIsResolvedAgainstThePipelineFile) {
  TempDir tmp;
  write_rig_recording(tmp / "data" / "rec");
  fs::create_directories(tmp / "pipelines");
  const Observed o = run_file(write_pipeline(tmp / "pipelines", "dir: ../data/rec"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.topic("rig/voltage").size(), 5u);
}

TEST(ReplayRecording, HalfWrittenLastRowEndsTheTopicWithAWarning) {
  TempDir tmp;
  write_meta(tmp / "rec", {{"rig/voltage", "scalar", "rig.voltage.csv"}});
  write_file(tmp / "rec" / "rig.voltage.csv", "t,value\n0.1,1\n0.2,2\n0.3,3");  // cut in the last row
  const Observed o = run_file(write_pipeline(tmp.path(), "dir: rec"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(scalar_values(o.topic("rig/voltage")), (std::vector<double>{1, 2}));
  EXPECT_TRUE(contains(o.events, "rig.voltage.csv:4: half-written last row ignored"));
  for (const auto& n : o.result.nodes) {
    if (n.name == "replay") {
      EXPECT_EQ(n.dropped, 1u);  // the half row, counted
    }
  }
}

TEST(ReplayRecording, MalformedRowStopsTheRunNamingFileAndLine) {
  TempDir tmp;
  write_meta(tmp / "rec", {{"rig/voltage", "scalar", "rig.voltage.csv"}});
  write_file(tmp / "rec" / "rig.voltage.csv", "t,value\n0.1,1\n0.2,oops\n0.3,3\n");
  const Observed o = run_file(write_pipeline(tmp.path(), "dir: rec"));
  EXPECT_FALSE(o.result.ok);
  EXPECT_THAT(o.result.error, HasSubstr("node 'replay' (replay.recording) failed at t="));
  EXPECT_THAT(o.result.error, HasSubstr((tmp / "rec" / "rig.voltage.csv").string() + ":3: "));

  // A header that does not fit the type is found before the run.
  write_file(tmp / "rec" / "rig.voltage.csv", "t,volts\n0.1,1\n");
  const fs::path file = write_pipeline(tmp.path(), "dir: rec");
  EXPECT_THAT(tipcast_test::build_errors(tipcast_test::read_file(file), file.string()),
              HasSubstr("rig.voltage.csv:1: header must start with t,value"));
}

TEST(ReplayRecording, ReplayOfARecordingReproducesTheRecordedRun) {
  TempDir tmp;
  write_file(tmp / "gen.yaml", R"(name: gen
duration: 0.5
nodes:
  sig: {kind: basic.signal, params: {shape: noise, amplitude: 0.3, rate: 200}}
  g:   {kind: basic.gain, params: {gain: -2, offset: 0.25}, inputs: {in: sig/out}}
)");
  const std::map<std::string, std::string> env = {{"TIPCAST_PLUGIN_PATH", ""}};
  auto r = tipcast_test::run_tipcast(
      {"run", (tmp / "gen.yaml").string(), "--fast", "--no-server", "--quiet", "--record", (tmp / "rec").string()}, env);
  ASSERT_EQ(r.exit_code, 0) << r.err;

  // Everything replayed and re-recorded: the same rows, byte for byte.
  write_file(tmp / "all.yaml", "name: all\nduration: 0.5\nnodes:\n  replay: {kind: replay.recording, params: {dir: rec}}\n");
  r = tipcast_test::run_tipcast(
      {"run", (tmp / "all.yaml").string(), "--fast", "--no-server", "--quiet", "--record", (tmp / "rec2").string()}, env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto original = tipcast_test::read_tree(tmp / "rec");
  const auto replayed = tipcast_test::read_tree(tmp / "rec2");
  ASSERT_TRUE(original.count("sig.out.csv") && original.count("g.out.csv"));
  EXPECT_EQ(replayed.at("sig.out.csv"), original.at("sig.out.csv"));
  EXPECT_EQ(replayed.at("g.out.csv"), original.at("g.out.csv"));

  // Only the source replayed, the gain run again on it under its old name: same output.
  write_file(tmp / "part.yaml", R"(name: part
duration: 0.5
nodes:
  replay: {kind: replay.recording, params: {dir: rec, topics: [sig/out]}}
  g:   {kind: basic.gain, params: {gain: -2, offset: 0.25}, inputs: {in: sig/out}}
)");
  r = tipcast_test::run_tipcast(
      {"run", (tmp / "part.yaml").string(), "--fast", "--no-server", "--quiet", "--record", (tmp / "rec3").string()}, env);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(tipcast_test::read_file(tmp / "rec3" / "g.out.csv"), original.at("g.out.csv"));
}

}  // namespace
