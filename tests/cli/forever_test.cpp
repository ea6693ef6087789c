// tipcast run FILE --forever (issue 17, "time to look"): the run goes on past the file's
// duration until SIGINT or SIGTERM, which are then its expected end: the recording is
// flushed, the summary written, the exit status 0. --duration with it is a usage error;
// without it an interrupted run still exits 1, and a second signal still kills at once.
#include <csignal>
#include <sstream>

#include "cli_util.hpp"

namespace cli_test {
namespace {

/// A 1 kHz sine through a gain, scored; the file says 1 s.
constexpr const char* kShortPipeline =
    "name: short\nclock: realtime\nduration: 1\nnodes:\n"
    "  rig: {kind: basic.signal, params: {shape: sine, amplitude: 0.01, frequency: 2, rate: 1000}}\n"
    "  gain: {kind: basic.gain, inputs: {in: rig/out}}\n"
    "  eval: {kind: eval.score, inputs: {value: gain/out, reference: rig/out}}\n";

/// Starts `tipcast run FILE OPTIONS` in the background recording into DIR/rec, waits until
/// the recording has rows, sleeps `wait_s` more, runs `kill_commands` ($pid set) and
/// returns the outcome.
CommandResult signalled_run(const TempDir& tmp, const std::string& options, double wait_s,
                            const std::string& kill_commands) {
  write_file(tmp / "short.yaml", kShortPipeline);
  const std::string script = "\"$0\" run \"$1\" " + options +
                             " --record \"$2\" --summary-json \"$3\" & pid=$!\n"
                             "for i in $(seq 1 600); do [ -s \"$2/gain.out.csv\" ] && break; sleep 0.05; done\n"
                             "sleep " + std::to_string(wait_s) + "; " + kill_commands + "\nwait $pid; exit $?\n";
  return run_command("/bin/sh", {"-c", script, tipcast_binary().string(), (tmp / "short.yaml").string(),
                                 (tmp / "rec").string(), (tmp / "s.json").string()});
}

TEST(CliForever, RunsPastTheFileDurationAndASigintEndsItCleanlyWithExit0) {
  for (const char* sig : {"INT", "TERM"}) {
    TempDir tmp;
    // Realtime: 2.5 s of wall time after the first rows is well past the file's 1 s.
    const auto r = signalled_run(tmp, "--forever --no-server", 2.5, std::string("kill -") + sig + " $pid");
    ASSERT_EQ(r.exit_code, 0) << sig << ": " << describe(r);
    EXPECT_NE(r.err.find(std::string("stopped by SIG") + sig + " at t="), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("interrupted at t="), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("received: stopping and flushing"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("warning"), std::string::npos) << "the expected end is no warning: " << r.err;
    // The summary is complete and says how far it went.
    const auto j = read_json(tmp / "s.json");
    const double sim = j["sim_duration_s"].get<double>();
    EXPECT_GT(sim, 2.0) << "past the file's duration of 1 s";
    EXPECT_LT(sim, 120.0);
    EXPECT_EQ(j["interrupted"], true);
    for (const char* node : {"rig", "gain", "eval"}) EXPECT_TRUE(j["nodes"].contains(node)) << node;
    EXPECT_GT(j["nodes"]["gain"]["out"].get<double>(), 2000.0);
    EXPECT_GT(j["metrics"]["eval"]["n"].get<double>(), 2000.0);
    EXPECT_GT(j["realtime_factor"].get<double>(), 0.0);
    // The recording is flushed: whole rows up to where it stopped.
    const auto gained = read_csv(tmp / "rec" / "gain.out.csv");
    ASSERT_GT(gained.size(), 2000u);
    EXPECT_NEAR(std::stod(gained.back()[0]), sim, 0.01);
    EXPECT_TRUE(fs::exists(tmp / "rec" / "meta.yaml"));
  }
}

TEST(CliForever, FastRunsFlatOutUntilStopped) {
  TempDir tmp;
  write_file(tmp / "short.yaml", kShortPipeline);
  const std::string script = "\"$0\" run \"$1\" --forever --fast --no-server --quiet --summary-json \"$2\" & pid=$!\n"
                             "sleep 1; kill -INT $pid; wait $pid; exit $?\n";
  const auto r = run_command("/bin/sh", {"-c", script, tipcast_binary().string(), (tmp / "short.yaml").string(),
                                         (tmp / "s.json").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto j = read_json(tmp / "s.json");
  EXPECT_GT(j["sim_duration_s"].get<double>(), 1.0) << "simulated time ran past the file's duration";
  EXPECT_GT(j["metrics"]["eval"]["n"].get<double>(), 1000.0);
}

TEST(CliForever, ARunWhoseSourcesFinishEndsByItselfWhereTheyStopped) {
  // The runtime reports the end time it was given when its queue runs dry; a --forever run
  // says where its last message was instead of 146 years.
  TempDir tmp;
  write_file(tmp / "finite.yaml", "name: finite\nclock: fast\nduration: 1\nnodes:\n"
                                  "  rig: {kind: basic.signal, params: {shape: sine, rate: 1000, stop: 3.5}}\n"
                                  "  gain: {kind: basic.gain, inputs: {in: rig/out}}\n");
  const auto r = run_fast(tmp / "finite.yaml", {"--forever", "--summary-json", (tmp / "s.json").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto j = read_json(tmp / "s.json");
  EXPECT_DOUBLE_EQ(j["sim_duration_s"].get<double>(), 3.5);
  EXPECT_EQ(j["interrupted"], false);
  EXPECT_EQ(j["nodes"]["gain"]["out"].get<double>(), 3501.0);
}

TEST(CliForever, PrintsWhereToLookAndHowToStop) {
  TempDir tmp;
  write_file(tmp / "short.yaml", kShortPipeline);
  const std::string script = "\"$0\" run \"$1\" --forever --listen 127.0.0.1:0 & pid=$!\n"
                             "sleep 1; kill -INT $pid; wait $pid; exit $?\n";
  const auto r = run_command("/bin/sh", {"-c", script, tipcast_binary().string(), (tmp / "short.yaml").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  if (r.err.find("monitoring on http://") == std::string::npos) GTEST_SKIP() << "this build has no monitoring server";
  const auto at = r.err.find("open http://127.0.0.1:");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/ in a browser; Ctrl-C stops the run", at), std::string::npos) << r.err;
}

TEST(CliForever, DurationWithForeverIsAUsageError) {
  TempDir tmp;
  write_file(tmp / "short.yaml", kShortPipeline);
  const auto r = run_fast(tmp / "short.yaml", {"--forever", "--duration", "5"});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_NE(r.err.find("--duration and --forever exclude each other"), std::string::npos) << r.err;
}

TEST(CliForever, WithoutForeverAnInterruptedRunStillExits1) {
  TempDir tmp;
  write_file(tmp / "long.yaml", std::string(kShortPipeline).replace(std::string(kShortPipeline).find("duration: 1"), 11,
                                                                     "duration: 120"));
  const std::string script = "\"$0\" run \"$1\" --no-server --quiet --summary-json \"$2\" & pid=$!\n"
                             "sleep 1; kill -INT $pid; wait $pid; exit $?\n";
  const auto r = run_command("/bin/sh", {"-c", script, tipcast_binary().string(), (tmp / "long.yaml").string(),
                                         (tmp / "s.json").string()});
  EXPECT_EQ(r.exit_code, 1) << describe(r);
  EXPECT_NE(r.err.find("interrupted at t="), std::string::npos) << r.err;
  EXPECT_EQ(read_json(tmp / "s.json")["interrupted"], true);
}

TEST(CliForever, ASecondSignalStillEndsTheProcessAtOnce) {
  TempDir tmp;
  // Sent while the process is stopped, so both are pending together (signals_test.cpp: two
  // kills in a row may be a scheduling slice apart on a loaded machine).
  const auto r = signalled_run(tmp, "--forever --no-server", 0.3, "kill -STOP $pid; kill -INT $pid; kill -TERM $pid; kill -CONT $pid");
  EXPECT_TRUE(r.exit_code == 128 + SIGTERM || r.exit_code == 128 + SIGINT) << describe(r);
  EXPECT_EQ(r.err.find("stopped by"), std::string::npos) << r.err;
}

// Blocked before any library's constructor: the threads OpenBLAS starts there must not
// take a stop request, or two requests sent in a row could be handled out of order.
TEST(CliForever, OnlyOneThreadTakesTheStopSignals) {
  TempDir tmp;
  const auto r = signalled_run(tmp, "--forever --no-server", 0.2,
                               "for t in /proc/$pid/task/*; do grep SigBlk $t/status; done; kill -INT $pid");
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  int threads = 0;
  int taking = 0;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("SigBlk:", 0) != 0) continue;
    ++threads;
    const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
    const unsigned long long stop_bits = (1ull << (SIGINT - 1)) | (1ull << (SIGTERM - 1));
    if ((mask & stop_bits) != stop_bits) ++taking;
  }
  EXPECT_GE(threads, 2) << "the main thread and the watcher at least: " << r.out;
  EXPECT_EQ(taking, 1) << "only the watcher: " << r.out;
}

TEST(CliForever, HelpSaysFastRunsFlatOutUntilStopped) {
  const auto r = run_tipcast({"run", "--help"});
  EXPECT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_NE(r.out.find("--forever"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("flat out until stopped"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace cli_test
