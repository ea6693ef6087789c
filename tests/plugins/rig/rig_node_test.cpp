// Node rig.mflm through the tipcast binary: pipelines/rig_only.yaml, recordings, encoder
// against the truth, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

using tipcast_test::read_file;
using tipcast_test::run_tipcast;
using tipcast_test::source_dir;
using tipcast_test::TempDir;

std::vector<std::vector<double>> read_csv(const std::filesystem::path& path) { return tipcast_test::read_numeric_csv(path); }

tipcast_test::CommandResult run_rig(const std::filesystem::path& dir, std::vector<std::string> extra) {
  std::vector<std::string> args = {"run", (source_dir() / "pipelines/rig_only.yaml").string(), "--quiet", "--duration", "12",
                                   "--record", dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_tipcast(args);
}

TEST(RigNode, PipelineRecordsTruthVoltageAndEncoderAtTheirRates) {
  TempDir tmp;
  const auto r = run_rig(tmp.path(), {});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string header = read_file(tmp / "rig.truth.csv").substr(0, 50);
  EXPECT_EQ(header.rfind("t,tip_w,tip_w_dot,tip_w_ddot,base_d,base_v,base_a\n", 0), 0u);
  const auto truth = read_csv(tmp / "rig.truth.csv");
  const auto voltage = read_csv(tmp / "rig.voltage.csv");
  const auto encoder = read_csv(tmp / "rig.encoder.csv");
  EXPECT_EQ(truth.size(), 24001u);  // 2 kHz over 12 s, both ends
  EXPECT_EQ(voltage.size(), 12001u);
  EXPECT_EQ(encoder.size(), 12001u);
  // The step: 2.68 V from 1 s to 11 s.
  EXPECT_EQ(voltage[999][1], 0.0);
  EXPECT_EQ(voltage[1000][1], 2.68);
  EXPECT_EQ(voltage[10999][1], 2.68);
  EXPECT_EQ(voltage[11000][1], 0.0);
  EXPECT_GT(truth.back()[4], 0.8);  // travelled about a metre
  const std::string meta = read_file(tmp / "meta.yaml");
  EXPECT_NE(meta.find("rig/truth"), std::string::npos);
}

TEST(RigNode, EncoderMatchesTheTruthWheelAngle) {
  const double counts_per_m = 2248.8 / (2.0 * std::numbers::pi * 0.0325);
  for (const std::string rate : {"0", "0.002"}) {
    TempDir tmp;
    const auto r = run_rig(tmp.path(), {"--set", "rig.encoder_error_rate=" + rate});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto truth = read_csv(tmp / "rig.truth.csv");
    const auto encoder = read_csv(tmp / "rig.encoder.csv");
    double max_err = 0;
    for (std::size_t k = 0; k < encoder.size(); ++k) {
      const auto& tr = truth[2 * k];
      ASSERT_EQ(tr[0], encoder[k][0]);
      max_err = std::max(max_err, std::abs(encoder[k][1] - std::floor(tr[4] * counts_per_m)));
    }
    const double edges = truth.back()[4] * counts_per_m;
    const double p = std::stod(rate);
    std::printf("error rate %s: %.0f counts, max |count - truth| = %.0f\n", rate.c_str(), edges, max_err);
    // A lost or doubled edge is a +-1 step: the walk stays within a few sigma of sqrt(N p).
    EXPECT_LE(max_err, 1.0 + 5.0 * std::sqrt(edges * p));
    if (p > 0) {
      EXPECT_GT(max_err, 1.0);
    }
  }
}

TEST(RigNode, SameSeedSameRecordingDifferentSeedDifferentEncoderErrors) {
  TempDir a, b, c;
  ASSERT_EQ(run_rig(a.path(), {"--set", "args.seed=7"}).exit_code, 0);
  ASSERT_EQ(run_rig(b.path(), {"--set", "args.seed=7"}).exit_code, 0);
  ASSERT_EQ(run_rig(c.path(), {"--set", "args.seed=8"}).exit_code, 0);
  for (const char* f : {"rig.truth.csv", "rig.encoder.csv", "rig.voltage.csv"}) {
    EXPECT_EQ(read_file(a / f), read_file(b / f)) << f;
  }
  EXPECT_EQ(read_file(a / "rig.truth.csv"), read_file(c / "rig.truth.csv"));  // the world has no randomness
  EXPECT_NE(read_file(a / "rig.encoder.csv"), read_file(c / "rig.encoder.csv"));
}

TEST(RigNode, ArgsReachTheRig) {
  TempDir tmp;
  const auto r = run_rig(tmp.path(), {"--set", "args.voltage=1.34", "--set", "args.step_start=2", "--set",
                                      "args.step_duration=5", "--set", "args.payload=0.03"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto voltage = read_csv(tmp / "rig.voltage.csv");
  EXPECT_EQ(voltage[1999][1], 0.0);
  EXPECT_EQ(voltage[2000][1], 1.34);
  EXPECT_EQ(voltage[7000][1], 0.0);
  const auto truth = read_csv(tmp / "rig.truth.csv");
  EXPECT_GT(truth.back()[4], 0.1);
  EXPECT_LT(truth.back()[4], 0.4);
}

TEST(RigNode, BadDisturbancesAreConfigurationErrors) {
  TempDir tmp;
  const auto r = run_rig(tmp.path(), {"--set", "rig.disturbances=[{kind: wobble, t: 1}]"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("wobble"), std::string::npos) << r.err;
}

TEST(RigNode, ScriptedHaltViaThePipeline) {
  TempDir tmp;
  const auto r = run_rig(tmp.path(), {"--set", "rig.disturbances=[{kind: halt, t: 6, duration: 2}]"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto truth = read_csv(tmp / "rig.truth.csv");
  EXPECT_EQ(truth[14000][5], 0.0);  // 7 s: held
  EXPECT_GT(truth[18000][5], 0.05);  // 9 s: driving again
}

}  // namespace
