// The signal family's thesis pipelines (issue 5) through the tipcast binary: each validates,
// and the walking-bias experiment shows the remover taking the zero-acceleration drift away
// (section 4.1.4) while the filter comparison scores every filter below the raw noise.
#include <gtest/gtest.h>

#include <cstdio>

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

TEST(SignalThesisPipelines, WalkingBiasAtOneGIsRemovedWithTheGravityTakenOffFirst) {
  // Figs. 4.7 and 4.9: at 1 g the thesis's remover took 90 % of the drift away. D.9's
  // constant branch (a quiet window replaced by its mean) keeps the bias, a mean keeps the
  // slow part that integrates to drift; with 9.81 taken off before the remover its zero
  // branch applies and the drift goes, as at zero acceleration.
  const auto s = run_summary({}, pipeline("walking_bias.yaml"));
  const double raw = s["metrics"]["eval_const_raw"]["max_abs_m"];
  const double held = s["metrics"]["eval_const_removed"]["max_abs_m"];
  const double g_off = s["metrics"]["eval_const_g_off"]["max_abs_m"];
  std::printf("1 g: raw %.3f m, constant branch %.3f m, gravity taken off first %.3f m\n", raw, held, g_off);
  EXPECT_GT(raw, 0.3);
  EXPECT_GT(held, 0.9 * raw);    // no real improvement (the former -1 %)
  EXPECT_LT(g_off, 0.2 * raw);   // at least 80 % better (thesis: 90 %)
  EXPECT_EQ(s["nodes"]["wb_g_off"]["errors"], 0);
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
  // Scored at 1 kHz over the rest before the start and the travel: the s_curve at 1 m/s
  // (10 m/s^2, 66.7 m/s^3) stops at 1 + 2 * 0.2449 + 0.5551 = 2.0449 s.
  EXPECT_EQ(s["metrics"]["eval"]["n"].get<int>(), 2045);
  EXPECT_LT(s["metrics"]["eval"]["max_abs_m"].get<double>(), 5.0);  // without the remover: about 8.9 m
}

TEST(SignalThesisPipelines, AccelSpeedErrorFallsWithSpeedOverTheTravel) {
  // Section 4.1.5 / Fig. 4.16: scored over the travel, the error falls with speed (the
  // thesis: 1.014-2.6 m at 0.15 m/s, 0.15-0.22 m at 1 m/s). Scored over a fixed 20 s it rose
  // (the velocity error left at the stop integrates on, longer the faster the run).
  auto mean_max = [](const char* speed) {
    double sum = 0;
    for (int seed = 1; seed <= 4; ++seed) {
      const auto s = run_summary({"--set", std::string("args.speed=") + speed, "--set", "args.seed=" + std::to_string(seed)},
                                 pipeline("accel_speed_tests.yaml"));
      sum += s["metrics"]["eval"]["max_abs_m"].get<double>() / 4;
    }
    return sum;
  };
  const double slow = mean_max("0.15"), fast = mean_max("1");
  std::printf("mean max error over the travel: %.3f m at 0.15 m/s, %.3f m at 1 m/s\n", slow, fast);
  EXPECT_GT(slow, 2.0 * fast);
}

}  // namespace
