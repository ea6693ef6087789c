// SIGINT and SIGTERM stop a run cleanly whichever thread the kernel hands them to (issue 16
// item 1). The pipeline uses a test-only plugin whose library starts threads with every
// signal unblocked when it is loaded, as OpenBLAS does when OpenCV pulls it in: with
// signals only blocked in tipcast's own threads, one of those threads took the signal and
// its default action killed the process (SIGTERM) or dropped it (SIGINT ignored on entry).
#include "cli_util.hpp"

namespace cli_test {
namespace {

const std::map<std::string, std::string> kSignalThreadsEnv = {
    {"TIPCAST_PLUGIN_PATH", fs::path(TIPCAST_SIGNAL_THREAD_PLUGIN).parent_path().string()}};

/// Starts a long realtime run through sigthreads.pass recording into DIR/rec, waits until
/// the recording has rows, runs `kill_commands` (with $pid set) and returns the outcome.
/// `preamble` runs in the shell first (say `trap '' INT`, inherited by the run).
CommandResult interrupted_run(const TempDir& tmp, const std::string& preamble, const std::string& kill_commands) {
  write_file(tmp / "long.yaml",
             "name: long\nclock: realtime\nduration: 120\nnodes:\n"
             "  rig: {kind: basic.signal, params: {shape: sine, amplitude: 0.01, rate: 1000}}\n"
             "  hold: {kind: sigthreads.pass, inputs: {in: rig/out}}\n"
             "  gain: {kind: basic.gain, inputs: {in: hold/out}}\n");
  // A non-interactive shell starts `cmd &` with SIGINT ignored.
  const std::string script = preamble + "\n\"$0\" run \"$1\" --no-server --quiet --record \"$2\" --summary-json \"$3\" & pid=$!\n" +
                             "for i in $(seq 1 600); do [ -s \"$2/gain.out.csv\" ] && break; sleep 0.05; done\n"
                             "sleep 0.3; " + kill_commands + "\nwait $pid; exit $?\n";
  return run_command("/bin/sh", {"-c", script, tipcast_binary().string(), (tmp / "long.yaml").string(),
                                 (tmp / "rec").string(), (tmp / "s.json").string()},
                     kSignalThreadsEnv);
}

void expect_clean_stop(const TempDir& tmp, const CommandResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 1) << what << ": " << describe(r);
  EXPECT_NE(r.err.find("interrupted at t="), std::string::npos) << what << ": " << r.err;
  ASSERT_TRUE(fs::exists(tmp / "rec" / "meta.yaml")) << what;
  const auto source = read_csv(tmp / "rec" / "rig.out.csv");  // whole rows only
  const auto gained = read_csv(tmp / "rec" / "gain.out.csv");
  ASSERT_GT(source.size(), 10u) << what;
  // The stop comes between two deliveries: the last sample may not have gone through both.
  EXPECT_LE(source.size() - gained.size(), 2u) << what;
  ASSERT_TRUE(fs::exists(tmp / "s.json")) << what;
  const auto j = read_json(tmp / "s.json");
  EXPECT_EQ(j["interrupted"], true) << what;
  EXPECT_LT(j["sim_duration_s"].get<double>(), 120.0) << what;
  EXPECT_EQ(j["nodes"]["hold"]["kind"], "sigthreads.pass") << what;
}

TEST(CliSignals, StopIsCleanWhenALibraryThreadTakesTheSignal) {
  for (const char* sig : {"INT", "TERM"}) {
    for (const std::string preamble : {"", "trap '' INT"}) {
      TempDir tmp;
      const std::string what = std::string("SIG") + sig + (preamble.empty() ? "" : ", SIGINT ignored on entry");
      expect_clean_stop(tmp, interrupted_run(tmp, preamble, std::string("kill -") + sig + " $pid"), what);
    }
  }
}

TEST(CliSignals, ASecondStopRequestEndsTheProcessAtOnce) {
  TempDir tmp;
  // The second signal comes while the first one's stop and flush are under way. Both are
  // sent while the process is stopped, so that they are pending together when it goes on: two
  // kills in a row leave the shell free to be descheduled between them on a loaded machine,
  // and the clean stop then finished before the second arrived (this test failed so once in
  // a full local run, CliForever's twin once in CI).
  const auto r = interrupted_run(tmp, "", "kill -STOP $pid; kill -INT $pid; kill -TERM $pid; kill -CONT $pid");
  // Killed by whichever of the two was handled second (two library threads may run the
  // handler at the same time), not the clean exit 1.
  EXPECT_TRUE(r.exit_code == 128 + SIGTERM || r.exit_code == 128 + SIGINT) << describe(r);
  EXPECT_EQ(r.err.find("interrupted at t="), std::string::npos) << r.err;
}

}  // namespace
}  // namespace cli_test
