// `tipcast sweep` (docs/cli.md#sweep): every combination of the grids, in parallel,
// summary.csv and summary.md; a run that fails is reported and the others finish; a grid
// value that is a configuration error stops everything before any run.
#include <set>

#include "cli_util.hpp"
#include "tipcast/sweep.hpp"

namespace cli_test {
namespace {

constexpr const char* kSweepPipeline = R"(name: sweepable
clock: realtime
duration: 0.5
args: {amp: 0.01}
nodes:
  rig: {kind: basic.signal, params: {amplitude: "${amp}", rate: 100}}
  fusion: {kind: basic.gain, inputs: {in: rig/out}}
  eval: {kind: eval.score, inputs: {value: fusion/out, reference: rig/out}}
  eval_zero:
    kind: eval.score
    inputs: {value: zero/out, reference: rig/out}
  zero: {kind: basic.signal, params: {shape: constant, amplitude: 0, rate: 50}}
  probe: {kind: basic.probe, inputs: {in: rig/out}}
)";

struct Sweep {
  TempDir tmp;
  fs::path file = tmp / "sweep.yaml";
  fs::path out = tmp / "out";
  Sweep() { write_file(file, kSweepPipeline); }
  CommandResult run(const std::vector<std::string>& grids, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"sweep", file.string()};
    for (const auto& g : grids) args.insert(args.end(), {"--grid", g});
    args.insert(args.end(), {"--jobs", "2", "--out", out.string(), "--fast"});
    args.insert(args.end(), extra.begin(), extra.end());
    return run_tipcast(args);
  }
};

TEST(CliSweep, EveryCombinationRunsAndIsSummarised) {
  Sweep s;
  const auto r = s.run({"args.amp=0.01,0.02", "fusion.gain=1,2"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_NE(r.err.find("sweep: 4 runs, 0 failed"), std::string::npos) << describe(r);
  for (int i = 0; i < 4; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "run%04d", i);
    EXPECT_TRUE(fs::exists(s.out / "runs" / (std::string(name) + ".json"))) << name;
    EXPECT_TRUE(fs::exists(s.out / "runs" / (std::string(name) + ".log"))) << name;
  }

  const auto rows = read_csv(s.out / "summary.csv");
  ASSERT_EQ(rows.size(), 1u + 4 * 2) << read_file(s.out / "summary.csv");
  EXPECT_EQ(rows[0], (std::vector<std::string>{"args.amp", "fusion.gain", "eval", "rmse_m", "max_abs_m", "n",
                                               "rms_truth_m", "status"}));
  // The first grid varies slowest; one row per eval node of each run.
  const std::vector<std::pair<std::string, std::string>> combos = {{"0.01", "1"}, {"0.01", "2"}, {"0.02", "1"}, {"0.02", "2"}};
  for (std::size_t c = 0; c < combos.size(); ++c) {
    for (std::size_t e = 0; e < 2; ++e) {
      const auto& row = rows[1 + 2 * c + e];
      SCOPED_TRACE(read_file(s.out / "summary.csv"));
      EXPECT_EQ(row[0], combos[c].first);
      EXPECT_EQ(row[1], combos[c].second);
      EXPECT_EQ(row[2], e == 0 ? "eval" : "eval_zero");
      EXPECT_EQ(row[7], "ok");
    }
  }
  const double amp[] = {0.01, 0.01, 0.02, 0.02};
  const double gain[] = {1, 2, 1, 2};
  for (std::size_t c = 0; c < 4; ++c) {
    const auto& ev = rows[1 + 2 * c];
    const auto& zero = rows[2 + 2 * c];
    const double truth = std::stod(ev[6]);
    // A sine sampled over whole periods: RMS amplitude / sqrt(2) (51 samples, one extra at t = 0.5 s).
    EXPECT_NEAR(truth, amp[c] / std::sqrt(2.0), 0.01 * amp[c]);
    EXPECT_NEAR(std::stod(ev[3]), (gain[c] - 1) * truth, 1e-12);
    EXPECT_NEAR(std::stod(ev[4]), (gain[c] - 1) * amp[c], 1e-9);
    EXPECT_EQ(ev[5], "51");
    // Predicting "no deflection" scores its own rms truth.
    EXPECT_NEAR(std::stod(zero[3]), std::stod(zero[6]), 1e-15);
    // The summary agrees with the run's own summary.
    char name[16];
    std::snprintf(name, sizeof name, "run%04zu", c);
    const auto j = read_json(s.out / "runs" / (std::string(name) + ".json"));
    EXPECT_EQ(j["metrics"]["eval"]["n"], 51);
    EXPECT_NEAR(j["metrics"]["eval"]["rmse_m"].get<double>(), std::stod(ev[3]), 1e-15);
    EXPECT_EQ(j["metrics"]["eval"]["n"].get<int>(), std::stoi(ev[5]));
  }

  // summary.md: a row per combination, RMSE and max in mm per eval node, a mean-RMSE row.
  const auto md = lines_of(read_file(s.out / "summary.md"));
  std::vector<std::string> table;
  for (const auto& l : md) {
    if (l.rfind("## Distribution", 0) == 0) break;  // the second table: the distribution over the runs
    if (!l.empty() && l[0] == '|') table.push_back(l);
  }
  ASSERT_EQ(table.size(), 2u + 4 + 1) << read_file(s.out / "summary.md");
  EXPECT_EQ(table[0],
            "| args.amp | fusion.gain | eval RMSE (mm) | eval max (mm) | eval_zero RMSE (mm) | eval_zero max (mm) |");
  EXPECT_EQ(table[1], "| --- | --- | ---: | ---: | ---: | ---: |");
  EXPECT_EQ(table[2].rfind("| 0.01 | 1 | 0.000 | 0.000 | ", 0), 0u) << table[2];
  EXPECT_EQ(table[5].rfind("| 0.02 | 2 | 14.003 | 20.000 | ", 0), 0u) << table[5];
  EXPECT_EQ(table[6].rfind("| **mean RMSE** | | **5.251** | | **", 0), 0u) << table[6];
  for (const auto& row : table) {
    EXPECT_EQ(std::count(row.begin(), row.end(), '|'), 7) << "ragged table row: " << row;
  }
}

TEST(CliSweep, ARunThatFailsIsReportedAndTheOthersFinish) {
  Sweep s;
  // amp 0.02 with max 0.015: the probe throws on the first value above 15 mm.
  const auto r = s.run({"args.amp=0.01,0.02", "probe.max=1,0.015"});
  EXPECT_EQ(r.exit_code, 1) << describe(r);
  EXPECT_NE(r.err.find("sweep: 4 runs, 1 failed"), std::string::npos) << describe(r);
  EXPECT_NE(r.err.find("args.amp=0.02 probe.max=0.015: failed (node 'probe' (basic.probe) failed at t="), std::string::npos)
      << describe(r);
  const auto rows = read_csv(s.out / "summary.csv");
  ASSERT_EQ(rows.size(), 1u + 3 * 2 + 1) << read_file(s.out / "summary.csv");
  std::size_t ok = 0, failed = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& row = rows[i];
    if (row[0] == "0.02" && row[1] == "0.015") {
      ++failed;
      EXPECT_EQ(row[2], "");
      EXPECT_EQ(row[7].rfind("failed: node 'probe' (basic.probe) failed at t=", 0), 0u) << row[7];
      EXPECT_NE(row[7].find("probe: value 0.01541"), std::string::npos) << row[7];
    } else {
      ++ok;
      EXPECT_EQ(row[7], "ok");
      EXPECT_EQ(row[5], row[2] == "eval" ? "51" : row[5]);
    }
  }
  EXPECT_EQ(ok, 6u);
  EXPECT_EQ(failed, 1u);
  const std::string md = read_file(s.out / "summary.md");
  EXPECT_NE(md.find("| 0.02 | 0.015 | failed | | failed | |"), std::string::npos) << md;
  EXPECT_NE(md.find("1 of 4 runs failed; see summary.csv."), std::string::npos) << md;
  EXPECT_NE(read_file(s.out / "runs" / "run0003.log").find("tipcast: error: node 'probe'"), std::string::npos);
}

TEST(CliSweep, AConfigurationErrorInAnyCombinationStopsBeforeRunning) {
  Sweep s;
  const auto r = s.run({"args.amp=0.01,0.02", "rig.shape=sine,square"});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_EQ(r.err, s.file.string() +
                       ":6:3: error: parameter 'rig.shape' must be one of constant, step, sine, chirp, noise, got "
                       "'square' (from --set)\n");
  EXPECT_FALSE(fs::exists(s.out)) << "the sweep started";

  const auto unknown = s.run({"args.speed=1,2"});
  EXPECT_EQ(unknown.exit_code, 2) << describe(unknown);
  EXPECT_NE(unknown.err.find("--set args.speed: the pipeline has no argument 'speed'"), std::string::npos) << describe(unknown);
  EXPECT_FALSE(fs::exists(s.out));

  const auto node = s.run({"predictor.horizon=0.1,0.2"});
  EXPECT_EQ(node.exit_code, 2) << describe(node);
  EXPECT_NE(node.err.find("the pipeline has no node 'predictor'"), std::string::npos) << describe(node);
  EXPECT_FALSE(fs::exists(s.out));
}

TEST(CliSweep, FixedSetsAndDurationApplyToEveryRun) {
  Sweep s;
  const auto r = s.run({"fusion.gain=0,3"}, {"--set", "args.amp=0.02", "--duration", "0.2", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_EQ(r.err.find("sweep 1/2"), std::string::npos) << "--quiet still printed progress";
  const auto rows = read_csv(s.out / "summary.csv");
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[1][0], "0");
  EXPECT_EQ(rows[0], (std::vector<std::string>{"fusion.gain", "eval", "rmse_m", "max_abs_m", "n", "rms_truth_m", "status"}));
  EXPECT_EQ(rows[1][4], "21");  // 0.2 s at 100 Hz
  // Gain 0: the error is the truth, whose peak within 0.2 s of a 1 Hz sine is at t = 0.2 s.
  const double peak = 0.02 * std::sin(2 * std::numbers::pi * 0.2);
  EXPECT_NEAR(std::stod(rows[1][3]), peak, 1e-9);
  EXPECT_NEAR(std::stod(rows[3][3]), 2 * peak, 1e-9);  // gain 3: twice the truth
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// `sweep --help` says --fast is the default: a realtime pipeline swept without --fast runs
// on simulated time (each 0.5 s run used to take 0.5 s of wall clock); --realtime paces it.
TEST(CliSweep, RunsOnSimulatedTimeUnlessAskedForTheWallClock) {
  TempDir tmp;
  write_file(tmp / "sweep.yaml", kSweepPipeline);
  const auto fast = run_tipcast({"sweep", (tmp / "sweep.yaml").string(), "--grid", "fusion.gain=1,2", "--out",
                                 (tmp / "fast").string(), "--quiet"});
  ASSERT_EQ(fast.exit_code, 0) << describe(fast);
  for (const char* run : {"run0000.json", "run0001.json"}) {
    const auto j = read_json(tmp / "fast" / "runs" / run);
    EXPECT_GT(j["realtime_factor"].get<double>(), 5.0) << run << ": " << j.dump();
  }
  const auto paced = run_tipcast({"sweep", (tmp / "sweep.yaml").string(), "--grid", "fusion.gain=1", "--out",
                                  (tmp / "paced").string(), "--quiet", "--realtime"});
  ASSERT_EQ(paced.exit_code, 0) << describe(paced);
  const auto j = read_json(tmp / "paced" / "runs" / "run0000.json");
  EXPECT_LT(j["realtime_factor"].get<double>(), 1.5) << j.dump();
  const auto both = run_tipcast({"sweep", (tmp / "sweep.yaml").string(), "--grid", "fusion.gain=1", "--out",
                                 (tmp / "both").string(), "--fast", "--realtime"});
  EXPECT_EQ(both.exit_code, 2) << describe(both);
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// --cases: each named case is one run (crossed with the grids); its name leads the summaries;
// the distribution of each eval node's skill goes to summary.md and distribution.csv.
TEST(CliSweep, CasesRunOnceEachCrossedWithTheGrids) {
  Sweep s;
  write_file(s.tmp / "cases.yaml", "- name: small\n  set: {args.amp: 0.01}\n- name: large\n  set: {args.amp: 0.02}\n");
  const auto r = s.run({"fusion.gain=1,3"}, {"--cases", (s.tmp / "cases.yaml").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  // The count is the finishing order (two jobs at once: any order); the case and values are the run's.
  EXPECT_NE(r.err.find("/4 large fusion.gain=1: ok"), std::string::npos) << describe(r);
  const auto rows = read_csv(s.out / "summary.csv");
  ASSERT_EQ(rows.size(), 1u + 4 * 2) << read_file(s.out / "summary.csv");
  EXPECT_EQ(rows[0], (std::vector<std::string>{"case", "fusion.gain", "eval", "rmse_m", "max_abs_m", "n", "rms_truth_m",
                                               "status"}));
  const std::vector<std::pair<std::string, std::string>> order = {{"small", "1"}, {"small", "3"}, {"large", "1"}, {"large", "3"}};
  for (std::size_t c = 0; c < order.size(); ++c) {
    const auto& row = rows[1 + 2 * c];
    EXPECT_EQ(row[0], order[c].first);
    EXPECT_EQ(row[1], order[c].second);
    EXPECT_EQ(row[2], "eval");
    // The case's amplitude reached the run: RMS of a sine of that amplitude.
    EXPECT_NEAR(std::stod(row[6]), (c < 2 ? 0.01 : 0.02) / std::sqrt(2.0), 2e-4) << row[6];
  }
  // Skill of `eval` is gain - 1 (0, 2, 0, 2): median 1, p90 2, worst 2 in the first case with gain 3.
  const auto dist = read_csv(s.out / "distribution.csv");
  ASSERT_EQ(dist.size(), 3u) << read_file(s.out / "distribution.csv");
  EXPECT_EQ(dist[0], (std::vector<std::string>{"eval", "runs", "dropped", "skill_median", "skill_p90", "skill_worst",
                                               "worst_run", "coverage_95_median", "coverage_95_min"}));
  EXPECT_EQ(dist[1][0], "eval");
  EXPECT_EQ(dist[1][1], "4");
  EXPECT_NEAR(std::stod(dist[1][3]), 1.0, 1e-9);
  EXPECT_NEAR(std::stod(dist[1][4]), 2.0, 1e-9);
  EXPECT_NEAR(std::stod(dist[1][5]), 2.0, 1e-9);
  EXPECT_EQ(dist[1][6], "small fusion.gain=3");
  EXPECT_EQ(dist[1][7], "");  // eval.score of scalars: no coverage
  EXPECT_EQ(dist[2][0], "eval_zero");
  EXPECT_NEAR(std::stod(dist[2][5]), 1.0, 1e-9);  // predicting zero scores 1
  const std::string md = read_file(s.out / "summary.md");
  EXPECT_NE(md.find("| small | 1 | 0.000 | 0.000 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| eval | 4 | 1.000 | 2.000 | 2.000 | small fusion.gain=3 | - | - |"), std::string::npos) << md;

  // Cases alone, without a grid.
  fs::remove_all(s.out);
  const auto alone = run_tipcast({"sweep", s.file.string(), "--cases", (s.tmp / "cases.yaml").string(), "--out",
                                  s.out.string(), "--quiet"});
  ASSERT_EQ(alone.exit_code, 0) << describe(alone);
  EXPECT_EQ(read_csv(s.out / "summary.csv").size(), 1u + 2 * 2);
}

TEST(CliSweep, ABadCasesFileStopsBeforeAnyRunWithItsLine) {
  Sweep s;
  const auto cases = (s.tmp / "cases.yaml").string();
  auto sweep_with = [&](const std::string& text) {
    write_file(cases, text);
    return s.run({}, {"--cases", cases});
  };
  const auto not_list = sweep_with("name: a\n");
  EXPECT_EQ(not_list.exit_code, 2) << describe(not_list);
  EXPECT_EQ(not_list.err, cases + ":1:1: error: a cases file is a list of {name: NAME, set: {KEY: VALUE, ...}}\n");
  const auto duplicate = sweep_with("- {name: a}\n- {name: a, set: {args.amp: 2}}\n");
  EXPECT_EQ(duplicate.exit_code, 2);
  EXPECT_EQ(duplicate.err, cases + ":2:10: error: duplicate case name 'a' (first at line 1)\n");
  const auto nameless = sweep_with("- set: {args.amp: 2}\n");
  EXPECT_EQ(nameless.exit_code, 2);
  EXPECT_EQ(nameless.err, cases + ":1:3: error: a case needs a name\n");
  // Keys and values the pipeline refuses, at their line in the cases file; every case is
  // checked before any run starts.
  const auto refused = sweep_with(
      "- name: fine\n  set: {args.amp: 0.02}\n- name: typo\n  set:\n    fusion.gain: 2\n    predictor.horizon: 0.1\n"
      "- name: square\n  set: {rig.shape: square}\n");
  EXPECT_EQ(refused.exit_code, 2) << describe(refused);
  EXPECT_EQ(refused.err,
            cases + ":6:5: error: case 'typo': predictor.horizon=0.1: --set predictor.horizon: the pipeline has no node "
                    "'predictor'\n" +
                cases + ":8:9: error: case 'square': rig.shape=square: parameter 'rig.shape' must be one of constant, "
                        "step, sine, chirp, noise, got 'square' (from --set)\n");
  const auto no_arg = sweep_with("- {name: a, set: {args.speed: 1}}\n");
  EXPECT_EQ(no_arg.exit_code, 2);
  EXPECT_NE(no_arg.err.find(cases + ":1:19: error: case 'a': args.speed=1: --set args.speed: the pipeline has no argument 'speed'"),
            std::string::npos)
      << describe(no_arg);
  EXPECT_FALSE(fs::exists(s.out)) << "the sweep started";

  const auto missing = run_tipcast({"sweep", s.file.string(), "--cases", (s.tmp / "none.yaml").string(), "--out", s.out.string()});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.yaml:0:0: error: cannot read the cases file"), std::string::npos) << describe(missing);
  const auto neither = run_tipcast({"sweep", s.file.string(), "--out", s.out.string()});
  EXPECT_EQ(neither.exit_code, 2);
  EXPECT_NE(neither.err.find("sweep needs --grid or --cases"), std::string::npos) << describe(neither);
  EXPECT_FALSE(fs::exists(s.out));
}

}  // namespace
}  // namespace cli_test

// pipelines/robustness/ (issue 19): the predictors on the family of rig variants.

namespace cli_test {
namespace {

fs::path robustness(const std::string& name) { return source_dir() / "pipelines" / "robustness" / name; }

std::vector<tipcast::SweepCase> cases_of(const std::string& name) {
  tipcast::Diagnostics diags;
  auto cases = tipcast::load_sweep_cases(robustness(name).string(), diags);
  EXPECT_TRUE(diags.empty()) << diags.str();
  return cases;
}

// Every variant of both sets builds with the robustness pipeline (what the sweep checks
// before its first run), and the sets are the sizes the issue asks for, apart by name and seed.
TEST(CliSweepRobustness, EveryCaseOfBothSetsValidates) {
  const auto tuning = cases_of("tuning.yaml");
  const auto evaluation = cases_of("evaluation.yaml");
  EXPECT_EQ(tuning.size(), 12u);
  EXPECT_EQ(evaluation.size(), 36u);
  std::set<std::string> seeds;
  for (const auto* set : {&tuning, &evaluation}) {
    for (const auto& c : *set) {
      std::vector<std::string> args = {"validate", robustness("predictors.yaml").string()};
      std::string seed;
      for (const auto& s : c.sets) {
        args.insert(args.end(), {"--set", s});
        if (s.rfind("args.seed=", 0) == 0) seed = s;
      }
      EXPECT_TRUE(seeds.insert(seed).second) << c.name << ": " << seed << " is used twice";
      const auto r = run_tipcast(args);
      EXPECT_EQ(r.exit_code, 0) << c.name << ": " << describe(r);
    }
  }
}

// The cases files are what scripts/make-rig-variants.py writes (fixed seeds, no hand edits),
// and the family's ranges hold in every case.
TEST(CliSweepRobustness, TheCasesFilesAreWhatTheScriptWrites) {
  TempDir tmp;
  const auto r = run_command("/usr/bin/env", {"python3", (source_dir() / "scripts" / "make-rig-variants.py").string(),
                                              "--out", tmp.path().string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"tuning.yaml", "evaluation.yaml"}) {
    EXPECT_EQ(read_file(tmp / name), read_file(robustness(name))) << name << " differs from what the script writes";
  }
  const std::map<std::string, std::pair<double, double>> ranges = {
      {"rig.platform_mass", {0.7 * 1.3072, 1.3 * 1.3072}}, {"rig.backlash", {0, 0.052}},
      {"rig.first_mode_frequency", {1.5, 4.0}},           {"rig.damping_ratio", {0.005, 0.05}},
      {"rig.payload", {0, 0.1}},                          {"rig.camera_lag_mean", {0.06, 0.15}},
      {"rig.camera_fps_max", {30, 60}},                   {"rig.cable_drag", {0, 0.8}},
      {"rig.torque_constant", {0.85 * 0.1297, 1.15 * 0.1297}}};
  for (const auto& c : cases_of("evaluation.yaml")) {
    std::map<std::string, std::string> set;
    for (const auto& s : c.sets) set[s.substr(0, s.find('='))] = s.substr(s.find('=') + 1);
    for (const auto& [key, range] : ranges) {
      ASSERT_TRUE(set.count(key)) << c.name << " sets no " << key;
      const double v = std::stod(set[key]);
      EXPECT_GE(v, range.first * (1 - 1e-3)) << c.name << " " << key;
      EXPECT_LE(v, range.second * (1 + 1e-3)) << c.name << " " << key;
    }
    EXPECT_EQ(set["args.payload"], set["rig.payload"]) << c.name << ": the predictors are told the starting payload";
    EXPECT_TRUE(set.count("args.voltage_profile") && set.count("rig.disturbances")) << c.name;
  }
}

// A slice of the evaluation set, 2 cases of 3 s: the summaries and the distribution exist,
// have a row per eval node of the pipeline, sane figures, and the same bytes on a second sweep.
TEST(CliSweepRobustness, ASliceOfTheEvaluationSetGivesTheDistribution) {
  TempDir tmp;
  const std::string text = read_file(robustness("evaluation.yaml"));
  const auto third = text.find("- name: evaluation-03");
  ASSERT_NE(third, std::string::npos);
  write_file(tmp / "slice.yaml", text.substr(0, third));
  std::string first_csv;
  for (const char* out : {"a", "b"}) {
    const auto r = run_tipcast({"sweep", robustness("predictors.yaml").string(), "--cases", (tmp / "slice.yaml").string(),
                                "--duration", "3", "--jobs", "2", "--quiet", "--out", (tmp / out).string()});
    ASSERT_EQ(r.exit_code, 0) << describe(r);
    const std::string csv = read_file(tmp / out / "summary.csv");
    if (first_csv.empty()) {
      first_csv = csv;
    } else {
      EXPECT_EQ(csv, first_csv) << "the same cases gave other scores";
    }
  }
  const auto dist = read_csv(tmp / "a" / "distribution.csv");
  ASSERT_EQ(dist.size(), 5u) << read_file(tmp / "a" / "distribution.csv");
  const std::vector<std::string> evals = {"eval_ekf3_mbp", "eval_ekf4_mbp", "eval_mbp", "eval_modal"};
  for (std::size_t i = 0; i < evals.size(); ++i) {
    const auto& row = dist[1 + i];
    SCOPED_TRACE(read_file(tmp / "a" / "distribution.csv"));
    EXPECT_EQ(row[0], evals[i]);
    EXPECT_EQ(row[1], "2");
    EXPECT_EQ(row[2], "0");
    const double median = std::stod(row[3]), p90 = std::stod(row[4]), worst = std::stod(row[5]);
    EXPECT_GT(median, 0.0);
    EXPECT_LE(median, p90);
    EXPECT_LE(p90, worst);
    EXPECT_TRUE(row[6] == "evaluation-01" || row[6] == "evaluation-02") << row[6];
    ASSERT_FALSE(row[7].empty()) << "predictions carry a coverage";
    EXPECT_GE(std::stod(row[7]), 0.0);
    EXPECT_LE(std::stod(row[7]), 1.0);
    EXPECT_LE(std::stod(row[8]), std::stod(row[7]));
  }
  const auto rows = read_csv(tmp / "a" / "summary.csv");
  ASSERT_EQ(rows.size(), 1u + 2 * 4);
  EXPECT_EQ(rows[1][0], "evaluation-01");
  EXPECT_EQ(rows[5][0], "evaluation-02");
  const std::string md = read_file(tmp / "a" / "summary.md");
  EXPECT_NE(md.find("## Distribution over the runs"), std::string::npos) << md;
  EXPECT_NE(md.find("| eval_modal | 2 | "), std::string::npos) << md;
}

}  // namespace
}  // namespace cli_test
