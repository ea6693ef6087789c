// `tipcast run` (docs/cli.md#run, docs/recording-format.md#run-summary): the summary, --duration, --set, the clock,
// and determinism of seeded runs.
#include "cli_util.hpp"

namespace cli_test {
namespace {

fs::path default_pipeline() { return source_dir() / "pipelines" / "default.yaml"; }

struct Scored {
  TempDir tmp;
  fs::path file = tmp / "scored.yaml";
  Scored() { write_file(file, kScoredPipeline); }
  /// Runs with a summary; returns it (fails the test on a non-zero exit).
  nlohmann::json summary(std::vector<std::string> extra = {}) {
    const fs::path out = tmp / ("summary" + std::to_string(runs_++) + ".json");
    extra.insert(extra.end(), {"--summary-json", out.string()});
    const auto r = run_fast(file, extra);
    EXPECT_EQ(r.exit_code, 0) << describe(r);
    return fs::exists(out) ? read_json(out) : nlohmann::json();
  }

 private:
  int runs_ = 0;
};

TEST(CliRun, SummaryJsonHasTheContractKeys) {
  Scored s;
  const auto j = s.summary({"--duration", "1"});
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["pipeline"], "scored");
  EXPECT_DOUBLE_EQ(j["sim_duration_s"].get<double>(), 1.0);
  EXPECT_TRUE(j["wall_s"].is_number());
  EXPECT_GT(j["wall_s"].get<double>(), 0.0);
  ASSERT_TRUE(j["realtime_factor"].is_number());
  EXPECT_NEAR(j["realtime_factor"].get<double>(), 1.0 / j["wall_s"].get<double>(),
              1e-6 * j["realtime_factor"].get<double>());

  ASSERT_TRUE(j["nodes"].is_object());
  const std::map<std::string, std::string> kinds = {{"rig", "basic.signal"},     {"noise", "basic.signal"},
                                                    {"fusion", "basic.gain"},    {"predictor", "basic.delay"},
                                                    {"eval", "eval.score"},      {"eval_noise", "eval.score"}};
  EXPECT_EQ(j["nodes"].size(), kinds.size());
  for (const auto& [name, kind] : kinds) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(j["nodes"].contains(name));
    const auto& n = j["nodes"][name];
    EXPECT_EQ(n["kind"], kind);
    for (const char* key : {"in", "out", "dropped", "errors"}) {
      ASSERT_TRUE(n[key].is_number_integer()) << key;
      EXPECT_GE(n[key].get<std::int64_t>(), 0) << key;
    }
    for (const char* key : {"mean_ns", "p99_ns"}) {
      ASSERT_TRUE(n[key].is_number()) << key;
      EXPECT_GE(n[key].get<double>(), 0.0) << key;
    }
    EXPECT_EQ(n["errors"], 0);
    EXPECT_EQ(n["dropped"], 0);
  }
  // 1 s at 1 kHz: samples at 0, 1 ms, ..., 1 s.
  EXPECT_EQ(j["nodes"]["rig"]["out"], 1001);
  EXPECT_EQ(j["nodes"]["rig"]["in"], 0);
  EXPECT_EQ(j["nodes"]["fusion"]["in"], 1001);
  EXPECT_EQ(j["nodes"]["fusion"]["out"], 1001);
  EXPECT_EQ(j["nodes"]["eval"]["in"], j["nodes"]["predictor"]["out"].get<int>() + 1001 - 50)
      << "the predictor's last 50 ms of output fall after the end";

  // Every eval node, and nothing else, is in metrics.
  ASSERT_TRUE(j["metrics"].is_object());
  EXPECT_EQ(j["metrics"].size(), 2u);
  for (const char* name : {"eval", "eval_noise"}) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(j["metrics"].contains(name));
    const auto& m = j["metrics"][name];
    for (const char* key : {"rmse_m", "max_abs_m", "rms_truth_m"}) {
      ASSERT_TRUE(m[key].is_number()) << key;
      EXPECT_GT(m[key].get<double>(), 0.0) << key;
    }
    ASSERT_TRUE(m["n"].is_number_integer());
    EXPECT_GT(m["n"].get<int>(), 900);
    EXPECT_LE(m["rmse_m"].get<double>(), m["max_abs_m"].get<double>());
  }
  // A 10 mm sine: its RMS is 10 mm / sqrt(2).
  EXPECT_NEAR(j["metrics"]["eval"]["rms_truth_m"].get<double>(), 0.01 / std::sqrt(2.0), 2e-4);
  // Persistence over 50 ms of a 2 Hz sine: |sin(x + 0.2 pi) - sin(x)| peaks at 2 sin(0.1 pi).
  EXPECT_NEAR(j["metrics"]["eval"]["max_abs_m"].get<double>(), 0.02 * std::sin(0.1 * std::numbers::pi), 1e-4);
}

TEST(CliRun, DurationComesFromTheFileOrTheOption) {
  Scored s;
  EXPECT_DOUBLE_EQ(s.summary()["sim_duration_s"].get<double>(), 2.0);
  const auto j = s.summary({"--duration", "0.25"});
  EXPECT_DOUBLE_EQ(j["sim_duration_s"].get<double>(), 0.25);
  EXPECT_EQ(j["nodes"]["rig"]["out"], 251);
}

TEST(CliRun, SetOverridesChangeTheResults) {
  Scored s;
  const auto base = s.summary({"--duration", "1"});
  const double rmse = base["metrics"]["eval"]["rmse_m"];

  // A node parameter: a gain of 2 makes the forecast much worse.
  const auto gain = s.summary({"--duration", "1", "--set", "fusion.gain=2"});
  EXPECT_GT(gain["metrics"]["eval"]["rmse_m"].get<double>(), 2 * rmse);
  EXPECT_EQ(gain["metrics"]["eval"]["rms_truth_m"], base["metrics"]["eval"]["rms_truth_m"]);

  // An argument: a shorter horizon makes the persistence forecast better.
  const auto horizon = s.summary({"--duration", "1", "--set", "args.horizon=0.01"});
  EXPECT_LT(horizon["metrics"]["eval"]["rmse_m"].get<double>(), 0.5 * rmse);

  // An argument that scales everything: the error relative to the truth stays the same.
  const auto amp = s.summary({"--duration", "1", "--set", "args.amp=0.02"});
  EXPECT_NEAR(amp["metrics"]["eval"]["rmse_m"].get<double>(), 2 * rmse, 1e-12);
  EXPECT_NEAR(amp["metrics"]["eval"]["rms_truth_m"].get<double>(),
              2 * base["metrics"]["eval"]["rms_truth_m"].get<double>(), 1e-12);

  // The last --set of a key wins; an override of a parameter not in the file works too.
  const auto twice = s.summary({"--duration", "1", "--set", "fusion.gain=5", "--set", "fusion.gain=2"});
  EXPECT_EQ(twice["metrics"]["eval"], gain["metrics"]["eval"]);
  const auto offset = s.summary({"--duration", "1", "--set", "fusion.offset=0.001"});
  EXPECT_NE(offset["metrics"]["eval"]["rmse_m"], base["metrics"]["eval"]["rmse_m"]);
}

TEST(CliRun, FastIgnoresTheFileClockAndRealtimeHonoursIt) {
  TempDir tmp;
  const fs::path file = tmp / "clock.yaml";
  write_file(file, "name: clock\nclock: realtime\nduration: 0.4\nnodes:\n  gen: {kind: basic.signal, params: {rate: 100}}\n");
  const auto fast = run_fast(file, {"--summary-json", (tmp / "fast.json").string()});
  ASSERT_EQ(fast.exit_code, 0) << describe(fast);
  const auto fj = read_json(tmp / "fast.json");
  EXPECT_LT(fj["wall_s"].get<double>(), 0.2) << "--fast was paced";
  EXPECT_GT(fj["realtime_factor"].get<double>(), 2.0);

  // Without --fast the file's realtime clock paces the run.
  const auto paced = run_tipcast({"run", file.string(), "--no-server", "--quiet", "--summary-json", (tmp / "rt.json").string()});
  ASSERT_EQ(paced.exit_code, 0) << describe(paced);
  const auto rj = read_json(tmp / "rt.json");
  EXPECT_GE(rj["wall_s"].get<double>(), 0.39);
  EXPECT_LT(rj["realtime_factor"].get<double>(), 1.05);
  EXPECT_EQ(rj["nodes"]["gen"]["out"], fj["nodes"]["gen"]["out"]);

  // --realtime paces a file whose clock is fast.
  write_file(file, "name: clock\nclock: fast\nduration: 0.3\nnodes:\n  gen: {kind: basic.signal, params: {rate: 100}}\n");
  const auto rt = run_tipcast({"run", file.string(), "--realtime", "--no-server", "--quiet", "--summary-json",
                               (tmp / "rt2.json").string()});
  ASSERT_EQ(rt.exit_code, 0) << describe(rt);
  EXPECT_GE(read_json(tmp / "rt2.json")["wall_s"].get<double>(), 0.29);
  const auto plain = run_tipcast({"run", file.string(), "--no-server", "--quiet", "--summary-json", (tmp / "f2.json").string()});
  ASSERT_EQ(plain.exit_code, 0) << describe(plain);
  EXPECT_LT(read_json(tmp / "f2.json")["wall_s"].get<double>(), 0.15);
}

TEST(CliRun, QuietRunPrintsNothingAndANormalRunReportsMetrics) {
  Scored s;
  const auto quiet = run_fast(s.file, {"--duration", "0.5"});
  EXPECT_EQ(quiet.exit_code, 0) << describe(quiet);
  EXPECT_EQ(quiet.err, "");
  EXPECT_EQ(quiet.out, "");
  const auto loud = run_tipcast({"run", s.file.string(), "--fast", "--no-server", "--duration", "0.5"});
  EXPECT_EQ(loud.exit_code, 0) << describe(loud);
  EXPECT_NE(loud.err.find("eval: rmse "), std::string::npos) << describe(loud);
  EXPECT_NE(loud.err.find("eval_noise: rmse "), std::string::npos) << describe(loud);
}

// A guarded predictor's figures (guard_fallback_share, ...) are in the summary's metrics but
// are not a score: the console reports only the eval nodes' scores.
TEST(CliRun, TheConsoleScoresOnlyEvalNodesNotAGuardsFigures) {
  const auto r = run_tipcast({"run", default_pipeline().string(), "--fast", "--no-server", "--duration", "1"});
  EXPECT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_NE(r.err.find("eval: rmse "), std::string::npos) << describe(r);
  EXPECT_EQ(r.err.find("predictor: rmse "), std::string::npos) << describe(r);
}

TEST(CliRun, DefaultPipelineRunsFastWithTheContractNodes) {
  TempDir tmp;
  const auto r = run_fast(default_pipeline(), {"--duration", "1", "--summary-json", (tmp / "s.json").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto j = read_json(tmp / "s.json");
  EXPECT_EQ(j["pipeline"], "default");
  for (const char* n : {"rig", "fusion", "predictor", "eval"}) EXPECT_TRUE(j["nodes"].contains(n)) << n;
  ASSERT_TRUE(j["metrics"].contains("eval"));
  EXPECT_GT(j["metrics"]["eval"]["n"].get<int>(), 0);
}

// --- determinism ----------------------------------------------------------------------

constexpr const char* kNoisy = R"(name: noisy
duration: 0.5
seed: ${seed}
args: {seed: 1}
nodes:
  noise:
    kind: basic.signal
    params: {shape: noise, amplitude: 0.5, rate: 2000}
  other:
    kind: basic.signal
    params: {shape: noise, amplitude: 1.0, offset: 3, rate: 700}
  gain:
    kind: basic.gain
    params: {gain: 3}
    inputs: {in: noise/out}
  decimated:
    kind: basic.decimator
    params: {factor: 3}
    inputs: {in: gain/out}
  delayed:
    kind: basic.delay
    params: {delay: 0.0123, retime: true}
    inputs: {in: other/out}
)";

TEST(CliDeterminism, SameSeedGivesIdenticalRecordings) {
  TempDir tmp;
  const fs::path file = tmp / "noisy.yaml";
  write_file(file, kNoisy);
  for (const char* dir : {"a", "b"}) {
    const auto r = run_fast(file, {"--record", (tmp / dir).string()});
    ASSERT_EQ(r.exit_code, 0) << describe(r);
  }
  const auto a = read_tree(tmp / "a");
  const auto b = read_tree(tmp / "b");
  for (const char* f : {"meta.yaml", "noise.out.csv", "other.out.csv", "gain.out.csv", "decimated.out.csv",
                        "delayed.out.csv", "runtime.events.csv"}) {
    EXPECT_TRUE(a.count(f)) << f;
  }
  EXPECT_EQ(a.size(), 7u);
  EXPECT_TRUE(a == b) << "two runs with the same seed differ";
  EXPECT_EQ(read_csv(tmp / "a" / "noise.out.csv").size(), 1002u);  // header + 0.5 s at 2 kHz + t = 0
  // The two sources draw from different streams.
  EXPECT_NE(read_csv(tmp / "a" / "noise.out.csv")[1][1], read_csv(tmp / "a" / "other.out.csv")[1][1]);
}

TEST(CliDeterminism, AnotherSeedGivesAnotherRecording) {
  TempDir tmp;
  const fs::path file = tmp / "noisy.yaml";
  write_file(file, kNoisy);
  ASSERT_EQ(run_fast(file, {"--record", (tmp / "one").string()}).exit_code, 0);
  const auto r = run_fast(file, {"--record", (tmp / "two").string(), "--set", "args.seed=2"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto one = read_tree(tmp / "one");
  const auto two = read_tree(tmp / "two");
  for (const char* f : {"noise.out.csv", "other.out.csv", "gain.out.csv", "decimated.out.csv", "delayed.out.csv"}) {
    ASSERT_TRUE(one.count(f) && two.count(f)) << f;
    EXPECT_NE(one.at(f), two.at(f)) << f << " did not change with the seed";
    // Same times, other values.
    const auto ra = read_csv(tmp / "one" / f), rb = read_csv(tmp / "two" / f);
    ASSERT_EQ(ra.size(), rb.size()) << f;
    for (std::size_t i = 1; i < ra.size(); ++i) ASSERT_EQ(ra[i][0], rb[i][0]) << f << " row " << i;
  }
  EXPECT_NE(one.at("meta.yaml").find("seed: 1\n"), std::string::npos) << one.at("meta.yaml");
  EXPECT_NE(two.at("meta.yaml").find("seed: 2\n"), std::string::npos) << two.at("meta.yaml");
  // And setting the seed back reproduces the first run exactly.
  ASSERT_EQ(run_fast(file, {"--record", (tmp / "three").string(), "--set", "args.seed=1"}).exit_code, 0);
  EXPECT_TRUE(read_tree(tmp / "three") == one);
}

}  // namespace
}  // namespace cli_test
