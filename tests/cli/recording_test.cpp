// Recording and replay through the binary (docs/recording-format.md): a record -> replay ->
// record round trip is exact, including images and their t_avail; a cut recording
// replays up to its last whole row; a malformed row stops the replay with FILE:LINE; and
// a node that throws stops the run (or is skipped) with the recording flushed and valid.
#include <charconv>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_util.hpp"

namespace cli_test {
namespace {

/// Checks that DIR is a readable recording: meta.yaml names every CSV, each CSV has the
/// columns of its type and whole rows only. Returns topic -> rows (header excluded).
std::map<std::string, std::vector<std::vector<std::string>>> check_recording(const fs::path& dir) {
  std::map<std::string, std::vector<std::vector<std::string>>> out;
  EXPECT_TRUE(fs::exists(dir / "meta.yaml")) << dir;
  if (!fs::exists(dir / "meta.yaml")) return out;
  const std::string meta = read_file(dir / "meta.yaml");
  EXPECT_EQ(meta.rfind("format: tipcast-recording/1\n", 0), 0u) << meta;
  const std::map<std::string, std::string> headers = {
      {"scalar", "t,value"}, {"vector3", "t,x,y,z"}, {"count", "t,count"}, {"image", "t,t_avail,file"},
      {"estimate", "t,value,rate,variance"}, {"prediction", "t,t_target,value,variance"}, {"event", "t,text"}};
  std::size_t topics = 0;
  for (const auto& line : lines_of(meta)) {
    // "  - {topic: rig/out, type: scalar, file: rig.out.csv}"
    const auto t0 = line.find("{topic: ");
    if (t0 == std::string::npos) continue;
    ++topics;
    const auto t1 = line.find(", type: ");
    const auto t2 = line.find(", file: ");
    const auto t3 = line.find('}');
    const std::string topic = line.substr(t0 + 8, t1 - t0 - 8);
    const std::string type = line.substr(t1 + 8, t2 - t1 - 8);
    const std::string file = line.substr(t2 + 8, t3 - t2 - 8);
    std::string expected_file = topic;
    for (char& c : expected_file) c = c == '/' ? '.' : c;
    EXPECT_EQ(file, expected_file + ".csv");
    const auto rows = read_csv(dir / file);
    EXPECT_FALSE(rows.empty()) << file;
    if (rows.empty()) continue;
    std::string header;
    for (const auto& f : rows[0]) header += (header.empty() ? "" : ",") + f;
    EXPECT_EQ(header, headers.at(type)) << file;
    for (std::size_t i = 1; i < rows.size(); ++i) {
      // Times: seconds with 9 decimals.
      const std::string& t = rows[i][0];
      EXPECT_TRUE(t.size() > 10 && t[t.size() - 10] == '.') << file << " row " << i << ": " << t;
    }
    out[topic].assign(rows.begin() + 1, rows.end());
  }
  EXPECT_GT(topics, 0u) << meta;
  return out;
}

std::string replay_pipeline(const fs::path& dir, const std::string& extra_params = "", const std::string& more_nodes = "") {
  return "name: replayed\nduration: 2\nnodes:\n  replay:\n    kind: replay.recording\n    params: {dir: \"" + dir.string() +
         "\"" + extra_params + "}\n" + more_nodes;
}

TEST(CliRecording, RecordReplayRecordIsExact) {
  TempDir tmp;
  write_file(tmp / "scored.yaml", kScoredPipeline);
  const auto first = run_fast(tmp / "scored.yaml",
                              {"--duration", "1", "--record", (tmp / "r1").string(), "--summary-json", (tmp / "s1.json").string()});
  ASSERT_EQ(first.exit_code, 0) << describe(first);
  const auto r1 = check_recording(tmp / "r1");
  for (const char* t : {"rig/out", "noise/out", "fusion/out", "predictor/out", "eval/error", "eval_noise/error", "runtime/events"}) {
    EXPECT_TRUE(r1.count(t)) << t;
  }
  EXPECT_EQ(r1.at("rig/out").size(), 1001u);

  // The same scoring graph, fed by the recording of its sources instead of the sources.
  const std::string scoring = R"(  eval:
    kind: eval.score
    inputs: {value: predictor/out, reference: rig/out}
  eval_noise:
    kind: eval.score
    inputs: {value: noise/out, reference: rig/out}
)";
  write_file(tmp / "replay.yaml",
             replay_pipeline(tmp / "r1", ", topics: [rig/out, noise/out, fusion/out, predictor/out]", scoring));
  const auto second = run_fast(tmp / "replay.yaml",
                               {"--duration", "1", "--record", (tmp / "r2").string(), "--summary-json", (tmp / "s2.json").string()});
  ASSERT_EQ(second.exit_code, 0) << describe(second);
  const auto r2 = check_recording(tmp / "r2");
  for (const char* f : {"rig.out.csv", "noise.out.csv", "fusion.out.csv", "predictor.out.csv", "eval.error.csv",
                        "eval_noise.error.csv"}) {
    EXPECT_EQ(read_file(tmp / "r1" / f), read_file(tmp / "r2" / f)) << f << " changed in the round trip";
  }
  // Same scores from the recording as from the sources.
  const auto s1 = read_json(tmp / "s1.json"), s2 = read_json(tmp / "s2.json");
  EXPECT_EQ(s1["metrics"], s2["metrics"]);
  EXPECT_EQ(s2["nodes"]["replay"]["kind"], "replay.recording");
  // Everything delivered in the first run was recorded and replayed (the predictor's last
  // 50 ms were due after the end).
  EXPECT_EQ(r2.at("predictor/out").size(), 951u);
  EXPECT_EQ(s2["nodes"]["replay"]["out"].get<std::size_t>(), 3 * 1001 + r2.at("predictor/out").size());
  EXPECT_EQ(s2["nodes"]["replay"]["dropped"], 0);
}

/// A recording made by hand: a camera whose frames reach the computer 15 ms after
/// mid-exposure, and a scalar topic.
void write_camera_recording(const fs::path& dir, int frames) {
  fs::create_directories(dir / "cam.frames");
  write_file(dir / "meta.yaml",
             "format: tipcast-recording/1\npipeline: handmade\nseed: 1\ntopics:\n"
             "  - {topic: cam/frames, type: image, file: cam.frames.csv}\n"
             "  - {topic: cam/exposure, type: scalar, file: cam.exposure.csv}\n");
  std::string csv = "t,t_avail,file\n", exposure = "t,value\n";
  for (int k = 0; k < frames; ++k) {
    cv::Mat img(6, 8, CV_8UC1, cv::Scalar(0));
    img.at<std::uint8_t>(k % 6, k % 8) = static_cast<std::uint8_t>(40 * k + 15);
    char name[32];
    std::snprintf(name, sizeof name, "cam.frames/%06d.png", k);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), img));
    char row[96];
    const long long t_ns = 10'000'000LL + k * 16'666'667LL;  // about 60 fps from 10 ms
    std::snprintf(row, sizeof row, "%lld.%09lld,%lld.%09lld,%s\n", t_ns / 1'000'000'000LL, t_ns % 1'000'000'000LL,
                  (t_ns + 15'000'000LL) / 1'000'000'000LL, (t_ns + 15'000'000LL) % 1'000'000'000LL, name);
    csv += row;
    // Values in tipcast's own form: the shortest text that reads back to the same double.
    char value[40];
    const auto end = std::to_chars(value, value + sizeof value, 0.001 * k + 1e-17).ptr;
    std::snprintf(row, sizeof row, "%lld.%09lld,%.*s\n", t_ns / 1'000'000'000LL, t_ns % 1'000'000'000LL,
                  static_cast<int>(end - value), value);
    exposure += row;
  }
  write_file(dir / "cam.frames.csv", csv);
  write_file(dir / "cam.exposure.csv", exposure);
}

long long nanos(const std::string& t) {
  const auto dot = t.find('.');
  return std::stoll(t.substr(0, dot)) * 1'000'000'000LL + std::stoll(t.substr(dot + 1));
}

TEST(CliRecording, ImagesAndTheirAvailabilityTimeSurviveTheRoundTrip) {
  TempDir tmp;
  write_camera_recording(tmp / "r0", 12);
  // A delay (retime false) keeps t and moves t_avail: a topic whose t_avail is later than t.
  const std::string late = R"(  late:
    kind: basic.delay
    params: {type: image, delay: 0.01}
    inputs: {in: cam/frames}
)";
  write_file(tmp / "a.yaml", replay_pipeline(tmp / "r0", "", late));
  const auto a = run_fast(tmp / "a.yaml", {"--duration", "0.5", "--record", (tmp / "r1").string()});
  ASSERT_EQ(a.exit_code, 0) << describe(a);
  const auto r1 = check_recording(tmp / "r1");
  ASSERT_EQ(r1.at("cam/frames").size(), 12u);
  ASSERT_EQ(r1.at("late/out").size(), 12u);
  // The replay reproduced the hand-made recording exactly, frames included.
  EXPECT_EQ(read_file(tmp / "r0" / "cam.frames.csv"), read_file(tmp / "r1" / "cam.frames.csv"));
  EXPECT_EQ(read_file(tmp / "r0" / "cam.exposure.csv"), read_file(tmp / "r1" / "cam.exposure.csv"));
  for (const auto& row : r1.at("cam/frames")) {
    const cv::Mat want = cv::imread((tmp / "r0" / row[2]).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat got = cv::imread((tmp / "r1" / row[2]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(got.type(), CV_8UC1) << row[2];
    EXPECT_EQ(cv::norm(want, got, cv::NORM_INF), 0.0) << row[2];
  }
  for (const auto& row : r1.at("late/out")) {
    EXPECT_EQ(nanos(row[1]) - nanos(row[0]), 25'000'000LL) << "t_avail of late/out: " << row[0] << " " << row[1];
    EXPECT_EQ(row[2].rfind("late.out/", 0), 0u) << row[2];
  }

  // Replay what was recorded, delaying the frames once more: the replay delivers each
  // frame at its t_avail, so the new delay's t_avail matches the recorded one's.
  const std::string again = R"(  late2:
    kind: basic.delay
    params: {type: image, delay: 0.01}
    inputs: {in: cam/frames}
)";
  write_file(tmp / "b.yaml", replay_pipeline(tmp / "r1", "", again));
  const auto b = run_fast(tmp / "b.yaml", {"--duration", "0.5", "--record", (tmp / "r2").string()});
  ASSERT_EQ(b.exit_code, 0) << describe(b);
  const auto r2 = check_recording(tmp / "r2");
  for (const char* f : {"cam.frames.csv", "cam.exposure.csv", "late.out.csv"}) {
    EXPECT_EQ(read_file(tmp / "r1" / f), read_file(tmp / "r2" / f)) << f << " changed in the round trip";
  }
  for (const char* d : {"cam.frames", "late.out"}) {
    EXPECT_TRUE(read_tree(tmp / "r1" / d) == read_tree(tmp / "r2" / d)) << d << " frames changed";
  }
  ASSERT_EQ(r2.at("late2/out").size(), r1.at("late/out").size());
  for (std::size_t i = 0; i < r2.at("late2/out").size(); ++i) {
    EXPECT_EQ(r2.at("late2/out")[i][0], r1.at("late/out")[i][0]);
    EXPECT_EQ(r2.at("late2/out")[i][1], r1.at("late/out")[i][1]);
  }
}

struct SmallRecording {
  TempDir tmp;
  fs::path rec = tmp / "rec";
  SmallRecording() {
    write_file(tmp / "src.yaml", R"(name: src
duration: 0.2
nodes:
  rig: {kind: basic.signal, params: {shape: noise, rate: 100}}
  late: {kind: basic.delay, params: {delay: 0.005, retime: true}, inputs: {in: rig/out}}
)");
    const auto r = run_fast(tmp / "src.yaml", {"--record", rec.string()});
    EXPECT_EQ(r.exit_code, 0) << describe(r);
    write_file(tmp / "replay.yaml", replay_pipeline(rec, "", "  probe: {kind: basic.probe, inputs: {in: rig/out}}\n"));
  }
};

TEST(CliRecording, CutRecordingReplaysUpToItsLastWholeRow) {
  SmallRecording s;
  const fs::path csv = s.rec / "rig.out.csv";
  const std::string whole = read_file(csv);
  const auto lines = lines_of(whole);
  ASSERT_EQ(lines.size(), 22u);  // header + t = 0 ... 0.2 s
  const std::string& last = lines.back();
  const std::string without_last = whole.substr(0, whole.size() - last.size() - 1);
  write_file(csv, without_last + last.substr(0, last.size() / 2));

  const auto r = run_fast(s.tmp / "replay.yaml",
                          {"--record", (s.tmp / "again").string(), "--summary-json", (s.tmp / "s.json").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_EQ(r.err, "[tipcast] warning: " + csv.string() + ":22: half-written last row ignored\n");
  EXPECT_EQ(read_file(s.tmp / "again" / "rig.out.csv"), without_last);
  EXPECT_EQ(read_file(s.tmp / "again" / "late.out.csv"), read_file(s.rec / "late.out.csv"));
  const auto events = check_recording(s.tmp / "again").at("runtime/events");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0][1], "replay: " + csv.string() + ":22: half-written last row ignored");
  EXPECT_EQ(read_json(s.tmp / "s.json")["nodes"]["probe"]["in"], 20);

  // A last row that only lacks its newline is half-written too.
  write_file(csv, without_last + last);
  const auto r2 = run_fast(s.tmp / "replay.yaml", {"--record", (s.tmp / "again2").string()});
  ASSERT_EQ(r2.exit_code, 0) << describe(r2);
  EXPECT_EQ(r2.err, "[tipcast] warning: " + csv.string() + ":22: half-written last row ignored\n");
  EXPECT_EQ(read_file(s.tmp / "again2" / "rig.out.csv"), without_last);
}

TEST(CliRecording, MalformedMiddleRowStopsTheReplayWithFileAndLine) {
  SmallRecording s;
  const fs::path csv = s.rec / "late.out.csv";
  auto lines = lines_of(read_file(csv));
  ASSERT_GT(lines.size(), 10u);
  lines[5] = lines[5].substr(0, lines[5].find(',')) + ",abc";  // line 6 of the file
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  write_file(csv, text);

  const auto r = run_fast(s.tmp / "replay.yaml",
                          {"--record", (s.tmp / "again").string(), "--summary-json", (s.tmp / "s.json").string()});
  EXPECT_EQ(r.exit_code, 1) << describe(r);
  const std::string where = csv.string() + ":6: column 'value': 'abc' is not a number";
  // The replay reads a topic's next row when it delivers one: the bad row (t = 0.045 s) is
  // met at the delivery of the row before it.
  EXPECT_EQ(r.err, "tipcast: error: node 'replay' (replay.recording) failed at t=0.035000000: " + where + "\n");
  // What came before the bad row was replayed and recorded, and the recording says why it ends.
  const auto again = check_recording(s.tmp / "again");
  EXPECT_EQ(again.at("rig/out").size(), 4u);
  ASSERT_EQ(again.at("runtime/events").size(), 1u);
  EXPECT_NE(again.at("runtime/events")[0][1].find(where), std::string::npos);
  const auto j = read_json(s.tmp / "s.json");
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["nodes"]["replay"]["errors"], 1);
}

TEST(CliRecording, BadHeaderIsAConfigurationError) {
  SmallRecording s;
  write_file(s.rec / "rig.out.csv", "time,value\n0.000000000,1\n");
  const auto r = run_fast(s.tmp / "replay.yaml", {"--record", (s.tmp / "again").string()});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_EQ(r.err, (s.tmp / "replay.yaml").string() + ":6:19: error: node 'replay': " + (s.rec / "rig.out.csv").string() +
                       ":1: header must start with t,value\n");
  EXPECT_FALSE(fs::exists(s.tmp / "again"));
  fs::remove(s.rec / "meta.yaml");
  const auto v = run_tipcast({"validate", (s.tmp / "replay.yaml").string()});
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.err.find("meta.yaml: no recording here (meta.yaml not found)"), std::string::npos) << describe(v);
}

// --- a node that throws -------------------------------------------------------------

std::string throwing_pipeline(const std::string& on_error) {
  return R"(name: throwing
duration: 0.5
nodes:
  rig: {kind: basic.signal, params: {shape: sine, rate: 100}}
  gain: {kind: basic.gain, inputs: {in: rig/out}}
  probe:
    kind: basic.probe
    params: {throw_at: 10}
    inputs: {in: gain/out})" +
         (on_error.empty() ? std::string() : "\n    on_error: " + on_error) + "\n";
}

TEST(CliErrorPolicy, ThrowingNodeStopsTheRunWithTheRecordingFlushed) {
  TempDir tmp;
  write_file(tmp / "p.yaml", throwing_pipeline(""));
  const auto r = run_fast(tmp / "p.yaml", {"--record", (tmp / "rec").string(), "--summary-json", (tmp / "s.json").string()});
  EXPECT_EQ(r.exit_code, 1) << describe(r);
  const std::string what = "node 'probe' (basic.probe) failed at t=0.090000000: probe: throw_at reached at message 10";
  EXPECT_EQ(r.err, "tipcast: error: " + what + "\n");
  const auto rec = check_recording(tmp / "rec");
  EXPECT_EQ(rec.at("rig/out").size(), 10u);  // up to the 10th message, t = 0.09 s
  EXPECT_EQ(rec.at("gain/out").size(), 10u);
  ASSERT_EQ(rec.at("runtime/events").size(), 1u);
  EXPECT_EQ(rec.at("runtime/events")[0][0], "0.090000000");
  EXPECT_EQ(rec.at("runtime/events")[0][1], what);
  const auto j = read_json(tmp / "s.json");
  EXPECT_EQ(j["ok"], false);
  EXPECT_EQ(j["error"], what);
  EXPECT_EQ(j["nodes"]["probe"]["errors"], 1);
  EXPECT_EQ(j["nodes"]["probe"]["in"], 10);
  EXPECT_DOUBLE_EQ(j["sim_duration_s"].get<double>(), 0.09);

  // `on_error: stop` written out is the same.
  write_file(tmp / "p.yaml", throwing_pipeline("stop"));
  const auto stop = run_fast(tmp / "p.yaml");
  EXPECT_EQ(stop.exit_code, 1);
  EXPECT_EQ(stop.err, r.err);
}

TEST(CliErrorPolicy, SkippedErrorsAreCountedAndTheRunGoesOn) {
  TempDir tmp;
  write_file(tmp / "p.yaml", throwing_pipeline("skip"));
  const auto r = run_fast(tmp / "p.yaml", {"--record", (tmp / "rec").string(), "--summary-json", (tmp / "s.json").string()});
  EXPECT_EQ(r.exit_code, 0) << describe(r);
  // A skipped fault is said on the console once per cause (issue 16 item 2), not silent.
  EXPECT_EQ(r.err, "[tipcast] warning: node 'probe' (basic.probe) failed at t=0.090000000: probe: throw_at reached at "
                   "message 10 (skipped)\n");
  const auto j = read_json(tmp / "s.json");
  EXPECT_EQ(j["ok"], true);
  EXPECT_EQ(j["nodes"]["probe"]["errors"], 1);
  EXPECT_EQ(j["nodes"]["probe"]["in"], 51);
  EXPECT_EQ(j["nodes"]["gain"]["errors"], 0);
  EXPECT_DOUBLE_EQ(j["sim_duration_s"].get<double>(), 0.5);
  const auto rec = check_recording(tmp / "rec");
  EXPECT_EQ(rec.at("rig/out").size(), 51u);
  ASSERT_EQ(rec.at("runtime/events").size(), 1u);
  EXPECT_EQ(rec.at("runtime/events")[0][1],
            "node 'probe' (basic.probe) failed at t=0.090000000: probe: throw_at reached at message 10 (skipped)");

  // Every message failing: all counted, the run still finishes.
  const auto all = run_fast(tmp / "p.yaml", {"--set", "probe.max=-2", "--summary-json", (tmp / "s2.json").string()});
  EXPECT_EQ(all.exit_code, 0) << describe(all);
  EXPECT_EQ(read_json(tmp / "s2.json")["nodes"]["probe"]["errors"], 51);
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

/// Starts a long realtime run recording into `rec`, waits until the recording exists (so
/// the signal handler is installed), sends `signal`, and returns the run's outcome.
CommandResult interrupt_recording_run(const TempDir& tmp, const char* signal) {
  write_file(tmp / "long.yaml",
             "name: long\nclock: realtime\nduration: 120\nnodes:\n"
             "  rig: {kind: basic.signal, params: {shape: sine, amplitude: 0.01, rate: 1000}}\n"
             "  gain: {kind: basic.gain, inputs: {in: rig/out}}\n");
  const std::string script = std::string("\"$0\" run \"$1\" --no-server --quiet --record \"$2\" --summary-json \"$3\" & pid=$!\n") +
                             "for i in $(seq 1 600); do [ -s \"$2/rig.out.csv\" ] && break; sleep 0.05; done\n"
                             "sleep 0.3; kill -" + signal + " $pid; wait $pid; exit $?\n";
  return run_command("/bin/sh", {"-c", script, tipcast_binary().string(), (tmp / "long.yaml").string(),
                                 (tmp / "rec").string(), (tmp / "s.json").string()});
}

}  // namespace

TEST(CliSignals, InterruptFlushesAValidRecordingAndExitsOne) {
  for (const char* signal : {"INT", "TERM"}) {
    TempDir tmp;
    const auto r = interrupt_recording_run(tmp, signal);
    EXPECT_EQ(r.exit_code, 1) << signal << ": " << describe(r);
    EXPECT_NE(r.err.find("interrupted at t="), std::string::npos) << r.err;
    const auto rec = check_recording(tmp / "rec");  // meta.yaml and every CSV whole
    ASSERT_GT(rec.at("rig/out").size(), 10u) << signal;
    // The stop comes between two deliveries: the gain may not have had the last sample yet.
    EXPECT_LE(rec.at("rig/out").size() - rec.at("gain/out").size(), 1u) << signal;
    const auto j = read_json(tmp / "s.json");
    EXPECT_EQ(j["interrupted"], true);
    EXPECT_LT(j["sim_duration_s"].get<double>(), 120.0);
  }
}

}  // namespace cli_test

namespace cli_test {
namespace {

/// The whole rows of a recorded CSV (header excluded); a cut last row (a SIGKILL inside a
/// write(2)) is left out.
std::vector<std::vector<std::string>> whole_rows_of(const fs::path& csv) {
  const std::string text = read_file(csv);
  auto lines = lines_of(text);
  if (!text.empty() && text.back() != '\n') lines.pop_back();
  std::vector<std::vector<std::string>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) rows.push_back(csv_fields(lines[i]));
  return rows;
}

}  // namespace

// Issue 16, item 6: `tipcast run pipelines/rig_only.yaml --realtime --record R`, SIGKILL
// after 3 s, left rig.webcam.csv and runtime.events.csv with their headers only (90 webcam
// PNGs on disk, none listed) and rig.camera.csv listing fewer frames than were written:
// rows reached the files in 64 KiB blocks per topic. The same run (rig_only.yaml, plus a
// node that warns every 0.5 s so that runtime/events has rows), killed about 3 s after the
// recording started.
// Where the simulation was at the kill is read from rig/accel: at 11 kHz its 64 KiB blocks
// reach the file every 0.12 s of simulated time, from the run's own thread, whatever the
// flusher does; on a loaded machine the realtime run may be behind the wall clock (then
// the wall-clock time of the kill is only an upper bound, checked as such).
// Pass: every topic's last whole row was delivered (t_avail for frames) within 1 s of
// simulated time before rig/accel's last row (the recorder flushes every 0.25 s of wall
// time); an image topic lists frames 000000, 000001, ... in order, each a whole PNG on
// disk, with at most 1.5 s of frames written but not listed; and the recording replays
// (exit 0) with every listed row delivered.
TEST(CliDurability, SigkilledRealtimeRunKeepsEveryTopicUpToAboutASecondBeforeTheKill) {
  TempDir tmp;
  write_file(tmp / "rig_status.yaml", read_file(source_dir() / "pipelines" / "rig_only.yaml") +
                                          "  status:\n    kind: coretest.warner\n"
                                          "    params: {count: 1000, period: 0.5, text: \"status: alive\", other: \"\"}\n");
  const std::string script =
      "\"$0\" run \"$1\" --realtime --no-server --quiet --record \"$2\" & pid=$!\n"
      "i=0; while [ ! -e \"$2/meta.yaml\" ] && [ $i -lt 3000 ]; do sleep 0.01; i=$((i+1)); done\n"
      "date +%s.%N; sleep 3; kill -KILL $pid; date +%s.%N; wait $pid; exit $?\n";
  const auto r = run_command("/bin/sh", {"-c", script, tipcast_binary().string(), (tmp / "rig_status.yaml").string(),
                                         (tmp / "rec").string()},
                             {{"TIPCAST_PLUGIN_PATH", fs::path(TIPCAST_CORETEST_PLUGIN).parent_path().string()}});
  ASSERT_EQ(r.exit_code, 128 + 9) << describe(r);
  const auto stamps = lines_of(r.out);
  ASSERT_EQ(stamps.size(), 2u) << describe(r);
  // Wall time from the recording's start to the kill: the realtime run starts just after
  // meta.yaml is written, so the simulation cannot have gone further.
  const double kill_wall_s = std::stod(stamps[1]) - std::stod(stamps[0]);
  ASSERT_GT(kill_wall_s, 2.9);

  const fs::path rec = tmp / "rec";
  struct Recorded {
    std::string topic, file;
    bool image = false;
    std::vector<std::vector<std::string>> rows;
  };
  std::vector<Recorded> topics;
  for (const auto& line : lines_of(read_file(rec / "meta.yaml"))) {
    // "  - {topic: rig/webcam, type: image, file: rig.webcam.csv}"
    const auto t0 = line.find("{topic: "), t1 = line.find(", type: "), t2 = line.find(", file: "), t3 = line.find('}');
    if (t0 == std::string::npos) continue;
    Recorded t{line.substr(t0 + 8, t1 - t0 - 8), line.substr(t2 + 8, t3 - t2 - 8), line.substr(t1 + 8, t2 - t1 - 8) == "image", {}};
    t.rows = whole_rows_of(rec / t.file);
    topics.push_back(std::move(t));
  }
  std::map<std::string, std::size_t> listed;
  for (const auto& t : topics) listed[t.topic] = t.rows.size();
  ASSERT_TRUE(listed.count("runtime/events") && listed.count("rig/webcam") && listed.count("rig/camera") &&
              listed.count("rig/accel"));
  const auto& accel = std::find_if(topics.begin(), topics.end(), [](const Recorded& t) { return t.topic == "rig/accel"; })->rows;
  ASSERT_FALSE(accel.empty());
  const double sim_s = std::stod(accel.back()[0]);  // where the run was, within 0.12 s
  std::printf("[durability] killed %.3f s (wall) after the recording started; rig/accel reached t = %.3f s\n", kill_wall_s,
              sim_s);
  EXPECT_LE(sim_s, kill_wall_s + 0.1) << "rig/accel is not a valid reference";
  const std::map<std::string, double> rates = {{"rig/camera", 60.0}, {"rig/webcam", 30.0}};
  for (const auto& [topic, file, image, rows] : topics) {
    ASSERT_FALSE(rows.empty()) << file << " has no rows, rig/accel has them up to t = " << sim_s << " s";
    const double delivered = std::stod(rows.back()[image ? 1 : 0]);
    std::printf("[durability] %-16s %6zu rows, last delivered at t = %.3f s: %.3f s before rig/accel's last, %.3f s before the kill\n",
                topic.c_str(), rows.size(), delivered, sim_s - delivered, kill_wall_s - delivered);
    EXPECT_GE(delivered, sim_s - 1.0) << file << ": the rows of the last " << sim_s - delivered << " s were lost";
    if (!image) continue;
    const std::string dir = file.substr(0, file.size() - 4);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      char name[32];
      std::snprintf(name, sizeof name, "/%06zu.png", k);
      ASSERT_EQ(rows[k][2], dir + name) << file << " row " << k + 1;
      const cv::Mat png = cv::imread((rec / rows[k][2]).string(), cv::IMREAD_UNCHANGED);
      ASSERT_FALSE(png.empty()) << rows[k][2] << " is listed but not a whole PNG";
      EXPECT_EQ(png.type(), CV_8UC1) << rows[k][2];
    }
    const auto on_disk = static_cast<std::size_t>(std::distance(fs::directory_iterator(rec / dir), fs::directory_iterator()));
    std::printf("[durability] %-16s %6zu PNGs on disk, %zu not listed\n", topic.c_str(), on_disk, on_disk - rows.size());
    EXPECT_GE(on_disk, rows.size()) << dir;
    EXPECT_LE(on_disk - rows.size(), static_cast<std::size_t>(1.5 * rates.at(topic)) + 1) << dir;
  }

  write_file(tmp / "replay.yaml", "name: replayed\nduration: 1000\nnodes:\n  replay: {kind: replay.recording, params: {dir: \"" +
                                      rec.string() + "\"}}\n"
                                      "  webcam: {kind: basic.probe, inputs: {in: rig/webcam}}\n"
                                      "  camera: {kind: basic.probe, inputs: {in: rig/camera}}\n"
                                      "  accel: {kind: basic.probe, inputs: {in: rig/accel}}\n");
  const auto replay = run_fast(tmp / "replay.yaml", {"--summary-json", (tmp / "s.json").string()});
  ASSERT_EQ(replay.exit_code, 0) << describe(replay);
  for (const auto& line : lines_of(replay.err)) EXPECT_NE(line.find("half-written last row ignored"), std::string::npos) << line;
  const auto s = read_json(tmp / "s.json");
  EXPECT_EQ(s["nodes"]["webcam"]["in"].get<std::size_t>(), listed.at("rig/webcam"));
  EXPECT_EQ(s["nodes"]["camera"]["in"].get<std::size_t>(), listed.at("rig/camera"));
  EXPECT_EQ(s["nodes"]["accel"]["in"].get<std::size_t>(), listed.at("rig/accel"));
}

}  // namespace cli_test

namespace cli_test {

// Issue 16, item 7: after a 0.5 s run recorded into a 2 s run's directory, rig.camera.csv
// had 24 rows and rig.camera/ still 110 PNGs. Pass: the second run is refused with exit 2
// and the reason before anything runs, the first recording untouched; with --overwrite
// the directory is exactly what a 0.5 s run into a new directory gives; a directory that
// is not a recording is never emptied, and an uncreatable one says the system's reason.
TEST(CliRecording, ExistingRecordingIsRefusedUnlessOverwrite) {
  TempDir tmp;
  const fs::path pipeline = source_dir() / "pipelines" / "rig_only.yaml";
  const fs::path rec = tmp / "rec";
  ASSERT_EQ(run_fast(pipeline, {"--duration", "2", "--record", rec.string()}).exit_code, 0);
  const auto first = read_tree(rec);
  const auto frames = [](const fs::path& dir) {
    return std::distance(fs::directory_iterator(dir / "rig.camera"), fs::directory_iterator());
  };
  ASSERT_GT(frames(rec), 100);

  const auto refused = run_fast(pipeline, {"--duration", "0.5", "--record", rec.string()});
  EXPECT_EQ(refused.exit_code, 2) << describe(refused);
  EXPECT_EQ(refused.err, "tipcast: error: --record " + rec.string() +
                             ": already holds a recording (meta.yaml); refusing to overwrite it without --overwrite\n");
  EXPECT_TRUE(read_tree(rec) == first) << "a refused run changed the recording";

  const auto again = run_fast(pipeline, {"--duration", "0.5", "--record", rec.string(), "--overwrite"});
  ASSERT_EQ(again.exit_code, 0) << describe(again);
  ASSERT_EQ(run_fast(pipeline, {"--duration", "0.5", "--record", (tmp / "fresh").string()}).exit_code, 0);
  EXPECT_TRUE(read_tree(rec) == read_tree(tmp / "fresh")) << "stale files left by the 2 s run";
  EXPECT_EQ(static_cast<std::ptrdiff_t>(read_csv(rec / "rig.camera.csv").size() - 1), frames(rec));

  write_file(tmp / "home" / "thesis.tex", "years of work\n");
  const auto home = run_fast(pipeline, {"--duration", "0.5", "--record", (tmp / "home").string(), "--overwrite"});
  EXPECT_EQ(home.exit_code, 2) << describe(home);
  EXPECT_EQ(home.err, "tipcast: error: --record " + (tmp / "home").string() +
                          ": is not empty and is not a tipcast recording (no meta.yaml); refusing to empty it\n");
  EXPECT_EQ(read_file(tmp / "home" / "thesis.tex"), "years of work\n");

  const auto proc = run_fast(pipeline, {"--duration", "0.5", "--record", "/proc/x"});
  EXPECT_EQ(proc.exit_code, 2) << describe(proc);
  EXPECT_EQ(proc.err, "tipcast: error: --record /proc/x: cannot create recording directory: No such file or directory\n");
}

}  // namespace cli_test
