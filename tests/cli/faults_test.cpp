// Runtime faults and recording durability through the binary (issue 9): a node that
// throws, one too slow for the realtime clock, one that allocates without bound; a run
// killed with SIGKILL while recording; a recording that hits a full disk. Every test
// states its pass criteria. The test-only node kinds come from tests/core/coretest_nodes.cpp
// (plugin "coretest"), loaded through TIPCAST_PLUGIN_PATH.
#include <sys/stat.h>

#include "cli_util.hpp"

namespace cli_test {
namespace {

const std::map<std::string, std::string> kCoretestEnv = {
    {"TIPCAST_PLUGIN_PATH", fs::path(TIPCAST_CORETEST_PLUGIN).parent_path().string()}};

using tipcast_test::kSanitized;

/// Every event text recorded in DIR/runtime.events.csv (column 2, quotes removed).
std::vector<std::string> recorded_events(const fs::path& dir) {
  std::vector<std::string> out;
  const auto rows = read_csv(dir / "runtime.events.csv");
  for (std::size_t i = 1; i < rows.size(); ++i) out.push_back(rows[i].at(1));
  return out;
}

/// Rows of a CSV file that end with a newline (the header excluded), and whether a cut
/// row follows them.
std::size_t whole_rows(const fs::path& csv, bool* cut_tail = nullptr) {
  const std::string text = read_file(csv);
  const auto newlines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
  if (cut_tail) *cut_tail = !text.empty() && text.back() != '\n';
  return newlines > 0 ? newlines - 1 : 0;
}

std::string replay_with_probe(const fs::path& rec) {
  return "name: replayed\nduration: 1000\nnodes:\n"
         "  replay: {kind: replay.recording, params: {dir: \"" +
         rec.string() +
         "\"}}\n"
         "  probe: {kind: basic.probe, inputs: {in: rig/out}}\n";
}

// Pass: the run stops with exit 1 and one error line naming the node and its kind; the
// error is in the summary and is the last recorded event.
TEST(CliFaults, ThrowingNodeIsReportedByName) {
  TempDir tmp;
  write_file(tmp / "p.yaml",
             "name: throws\nduration: 1\nnodes:\n"
             "  rig: {kind: basic.signal, params: {rate: 1000}}\n"
             "  thrower: {kind: basic.probe, params: {throw_at: 100}, inputs: {in: rig/out}}\n");
  const auto r = run_fast(tmp / "p.yaml", {"--record", (tmp / "rec").string(), "--summary-json", (tmp / "s.json").string()});
  EXPECT_EQ(r.exit_code, 1) << describe(r);
  EXPECT_EQ(r.err, "tipcast: error: node 'thrower' (basic.probe) failed at t=0.099000000: probe: throw_at reached at message 100\n");
  const auto j = read_json(tmp / "s.json");
  EXPECT_EQ(j["nodes"]["thrower"]["errors"], 1);
  EXPECT_NE(j["error"].get<std::string>().find("node 'thrower'"), std::string::npos);
  const auto events = recorded_events(tmp / "rec");
  ASSERT_FALSE(events.empty());
  EXPECT_NE(events.back().find("node 'thrower' (basic.probe) failed"), std::string::npos) << events.back();
}

// A node spending 2 ms on each 1 ms sample cannot keep up with the realtime clock.
// Pass: the run still completes (exit 0); the summary shows max lateness >= 0.5 s, at
// least one lateness event, and names the slow node as the busiest (> 50 % of the wall
// time); the recorded event names it too.
TEST(CliFaults, SlowNodeInRealtimeIsNamedAndItsLatenessVisible) {
  TempDir tmp;
  write_file(tmp / "p.yaml",
             "name: slow\nclock: realtime\nduration: 1\nnodes:\n"
             "  rig: {kind: basic.signal, params: {rate: 1000}}\n"
             "  slow: {kind: coretest.busy, params: {spin_us: 2000}, inputs: {in: rig/out}}\n");
  const auto r = run_tipcast({"run", (tmp / "p.yaml").string(), "--no-server", "--quiet", "--record",
                              (tmp / "rec").string(), "--summary-json", (tmp / "s.json").string()},
                             kCoretestEnv);
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto j = read_json(tmp / "s.json");
  EXPECT_GE(j["max_lateness_s"].get<double>(), 0.5);
  EXPECT_GE(j["late_events"].get<int>(), 1);
  EXPECT_EQ(j["busiest_node"], "slow");
  EXPECT_GT(j["busiest_share"].get<double>(), 0.5);
  EXPECT_GE(j["nodes"]["slow"]["mean_ns"].get<double>(), 1.9e6);
  const auto events = recorded_events(tmp / "rec");
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events[0].rfind("realtime: ", 0), 0u) << events[0];
  EXPECT_NE(events[0].find("s behind the wall clock; node 'slow' (coretest.busy) took "), std::string::npos) << events[0];
}

// A node that keeps 16 MiB per message, under a 1 GiB address-space limit (ulimit -v).
// The runtime cannot tell which node owns heap memory, so the bound is the process's; the
// failed allocation surfaces in the node that made it. Pass: exit 1 within the limit, one
// error naming node 'hog' and std::bad_alloc, the recording up to then valid.
// Not under ASan/TSan: their shadow memory needs terabytes of address space.
TEST(CliFaults, UnboundedAllocationFailsTheNodeByName) {
  if (kSanitized) GTEST_SKIP() << "RLIMIT_AS cannot be used with AddressSanitizer or ThreadSanitizer";
  TempDir tmp;
  write_file(tmp / "p.yaml",
             "name: hog\nduration: 10\nnodes:\n"
             "  rig: {kind: basic.signal, params: {rate: 1000}}\n"
             "  hog: {kind: coretest.hog, params: {chunk_mb: 16}, inputs: {in: rig/out}}\n");
  const auto r = run_command("/bin/bash",
                             {"-c", "ulimit -v 1048576 && exec \"$0\" run \"$1\" --fast --no-server --quiet --record \"$2\" --summary-json \"$3\"",
                              tipcast_binary().string(), (tmp / "p.yaml").string(), (tmp / "rec").string(),
                              (tmp / "s.json").string()},
                             kCoretestEnv);
  EXPECT_EQ(r.exit_code, 1) << describe(r);
  EXPECT_EQ(r.err.rfind("tipcast: error: node 'hog' (coretest.hog) failed at t=", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("bad_alloc"), std::string::npos) << r.err;
  const auto j = read_json(tmp / "s.json");
  EXPECT_EQ(j["nodes"]["hog"]["errors"], 1);
  // Under 1 GiB, at 16 MiB a message, fewer than 64 messages got through.
  EXPECT_LT(j["nodes"]["hog"]["in"].get<int>(), 64);
  EXPECT_GT(j["nodes"]["hog"]["in"].get<int>(), 0);
  const auto events = recorded_events(tmp / "rec");
  ASSERT_FALSE(events.empty());
  EXPECT_NE(events.back().find("node 'hog' (coretest.hog) failed"), std::string::npos);
}

// SIGKILL cannot be caught: what is on disk is what the writer had flushed. Pass: the
// killed run's directory has meta.yaml and whole rows only (flushes are whole rows), and
// it replays (exit 0, no warning) with every recorded row delivered.
TEST(CliDurability, SigkilledRecordingReplaysUpToItsLastWholeRow) {
  TempDir tmp;
  write_file(tmp / "long.yaml",
             "name: long\nclock: realtime\nduration: 120\nnodes:\n"
             "  rig: {kind: basic.signal, params: {shape: noise, amplitude: 0.01, rate: 20000}}\n");
  // Kill once more than 3 flushes (64 KiB each) of rig.out.csv are on disk.
  const std::string script =
      "\"$0\" run \"$1\" --no-server --quiet --record \"$2\" & pid=$!\n"
      "for i in $(seq 1 1200); do [ \"$(stat -c %s \"$2/rig.out.csv\" 2>/dev/null || echo 0)\" -gt 200000 ] && break; sleep 0.05; done\n"
      "kill -KILL $pid; wait $pid; exit $?\n";
  const auto r = run_command("/bin/sh", {"-c", script, tipcast_binary().string(), (tmp / "long.yaml").string(),
                                         (tmp / "rec").string()});
  EXPECT_EQ(r.exit_code, 128 + 9) << describe(r);
  ASSERT_TRUE(fs::exists(tmp / "rec" / "meta.yaml"));
  EXPECT_FALSE(fs::exists(tmp / "rec" / "meta.yaml.tmp"));
  bool cut = true;
  const std::size_t rows = whole_rows(tmp / "rec" / "rig.out.csv", &cut);
  EXPECT_FALSE(cut);
  EXPECT_GT(rows, 6000u);

  write_file(tmp / "replay.yaml", replay_with_probe(tmp / "rec"));
  const auto replay = run_fast(tmp / "replay.yaml", {"--summary-json", (tmp / "s.json").string()});
  ASSERT_EQ(replay.exit_code, 0) << describe(replay);
  EXPECT_EQ(replay.err, "");
  EXPECT_EQ(read_json(tmp / "s.json")["nodes"]["probe"]["in"].get<std::size_t>(), rows);
}

// A file-size limit of 64 KiB (ulimit -f, SIGXFSZ ignored so that write(2) fails with
// EFBIG, as it fails with ENOSPC on a full disk). Pass: the run stops with exit 1 and an
// error naming the file and the cause; the directory stays a valid, shorter recording:
// meta.yaml whole, the cut file at most one half row at its end, which the replay skips
// with its warning while delivering every whole row.
TEST(CliDurability, FullDiskStopsTheRunWithAClearErrorAndAValidShorterRecording) {
  TempDir tmp;
  write_file(tmp / "p.yaml",
             "name: big\nduration: 100\nnodes:\n"
             "  rig: {kind: basic.signal, params: {shape: noise, amplitude: 0.01, rate: 1000}}\n");
  const auto r = run_command(
      "/bin/bash",
      {"-c", "trap '' XFSZ; ulimit -f 64 && exec \"$0\" run \"$1\" --fast --no-server --quiet --record \"$2\"",
       tipcast_binary().string(), (tmp / "p.yaml").string(), (tmp / "rec").string()});
  const fs::path csv = tmp / "rec" / "rig.out.csv";
  EXPECT_EQ(r.exit_code, 1) << describe(r);
  EXPECT_EQ(r.err, "tipcast: error: recording: " + csv.string() +
                       ": write failed (File too large); the recording keeps the rows written before\n");
  EXPECT_EQ(fs::file_size(csv), 64u * 1024u);
  bool cut = false;
  const std::size_t rows = whole_rows(csv, &cut);
  EXPECT_GT(rows, 1000u);

  write_file(tmp / "replay.yaml", replay_with_probe(tmp / "rec"));
  const auto replay = run_fast(tmp / "replay.yaml", {"--summary-json", (tmp / "s.json").string()});
  ASSERT_EQ(replay.exit_code, 0) << describe(replay);
  if (cut) {
    EXPECT_EQ(replay.err, "[tipcast] warning: " + csv.string() + ":" + std::to_string(rows + 2) +
                              ": half-written last row ignored\n");
  } else {
    EXPECT_EQ(replay.err, "");
  }
  const auto j = read_json(tmp / "s.json");
  EXPECT_EQ(j["nodes"]["probe"]["in"].get<std::size_t>(), rows);
  EXPECT_EQ(j["nodes"]["replay"]["dropped"].get<int>(), cut ? 1 : 0);  // the half row, counted
}

}  // namespace
}  // namespace cli_test
