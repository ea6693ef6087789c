// The signal family's thesis pipelines (issue 5) through the tipcast binary: each validates,
// and the walking-bias experiment shows the remover taking the zero-acceleration drift away
// (section 4.1.4) while the filter comparison scores every filter below the raw noise.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

std::string pipeline(const std::string& name) { return (tipcast_test::source_dir() / "pipelines/thesis" / name).string(); }

nlohmann::json run_summary(const std::vector<std::string>& extra, const std::string& file) {
  tipcast_test::TempDir dir;
  std::vector<std::string> args = {"run", file, "--summary-json", (dir / "s.json").string(), "--quiet", "--no-server"};
  args.insert(args.end(), extra.begin(), extra.end());
  const auto r = tipcast_test::run_tipcast(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(tipcast_test::read_file(dir / "s.json"));
}

TEST(SignalThesisPipelines, Validate) {
  for (const char* name : {"filter_comparison.yaml", "walking_bias.yaml", "accel_speed_tests.yaml"}) {
    const auto r = tipcast_test::run_tipcast({"validate", pipeline(name)});
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
  }
}

TEST(SignalThesisPipelines, WalkingBiasRemoverClearsTheRestDrift) {
  const auto s = run_summary({}, pipeline("walking_bias.yaml"));
  const double raw = s["metrics"]["eval_zero_raw"]["max_abs_m"], removed = s["metrics"]["eval_zero_removed"]["max_abs_m"];
  EXPECT_GT(raw, 0.5);                 // metres of drift in 14 s without it (thesis: 1.079 m)
  EXPECT_LT(removed, 0.05 * raw);      // at least 95 % better (thesis: 100 %)
  EXPECT_EQ(s["nodes"]["wb"]["errors"], 0);
}

TEST(SignalThesisPipelines, FilterComparisonScoresEveryFilter) {
  const auto s = run_summary({"--duration", "3"}, pipeline("filter_comparison.yaml"));
  const double raw = s["metrics"]["eval_static_raw"]["rmse_m"];
  EXPECT_GT(raw, 0.3);  // the rig's 3.36 m/s^2 peak to peak at rest
  for (const char* f : {"lowpass", "moving_average", "savitzky_golay", "lowess"}) {
    const double sd = s["metrics"][std::string("eval_static_") + f]["rmse_m"];
    EXPECT_LT(sd, raw / 3) << f;
  }
}

TEST(SignalThesisPipelines, AccelSpeedTestRuns) {
  const auto s = run_summary({"--set", "args.speed=1"}, pipeline("accel_speed_tests.yaml"));
  EXPECT_GT(s["metrics"]["eval"]["n"].get<int>(), 10000);
  EXPECT_LT(s["metrics"]["eval"]["max_abs_m"].get<double>(), 5.0);  // without the remover: about 8.9 m
}

}  // namespace
