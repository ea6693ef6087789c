// rig.mflm's `drive` (issue 17): `step`, the default, is the rig as it always was, bit for
// bit; `cycle` follows the table of tipcast/models/drive_cycle.hpp (and of the node's header),
// repeating every 40 s, and drives the platform forward and back.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "tipcast/models/drive_cycle.hpp"

namespace {

using tipcast_test::run_tipcast;
using tipcast_test::source_dir;
using tipcast_test::TempDir;

/// 81 s of the rig alone on `drive: cycle` (two cycles and a bit), voltage and truth recorded.
tipcast_test::CommandResult run_cycle(const TempDir& tmp, const std::string& voltage) {
  tipcast_test::write_file(tmp / "cycle.yaml",
                           "name: cycle\nclock: fast\nduration: 81\nnodes:\n"
                           "  rig: {kind: rig.mflm, params: {drive: cycle, voltage: " + voltage + "}}\n"
                           "record: {topics: [rig/voltage, rig/truth]}\n");
  return run_tipcast({"run", (tmp / "cycle.yaml").string(), "--quiet", "--no-server", "--record", (tmp / "rec").string()});
}

TEST(RigDriveCycle, StepIsTheDefaultBitForBit) {
  TempDir by_default, step, cycle;
  const auto run = [](const TempDir& dir, std::vector<std::string> extra) {
    std::vector<std::string> args = {"run", (source_dir() / "pipelines/rig_only.yaml").string(), "--fast", "--quiet",
                                     "--duration", "3", "--record", dir.path().string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_tipcast(args);
  };
  ASSERT_EQ(run(by_default, {}).exit_code, 0);
  ASSERT_EQ(run(step, {"--set", "rig.drive=step"}).exit_code, 0);
  ASSERT_EQ(run(cycle, {"--set", "rig.drive=cycle"}).exit_code, 0);
  const auto reference = tipcast_test::read_tree(by_default.path());
  ASSERT_GT(reference.size(), 5u);
  EXPECT_TRUE(reference == tipcast_test::read_tree(step.path())) << "drive: step changed the recording";
  // Over these 3 s the cycle is the default step's start: at rest, then 2.68 V from 1 s.
  EXPECT_EQ(reference.at("rig.voltage.csv"), tipcast_test::read_tree(cycle.path()).at("rig.voltage.csv"))
      << "the cycle starts as the default step does";
}

TEST(RigDriveCycle, CycleFollowsTheTableAndRepeatsEvery40s) {
  TempDir tmp;
  const auto r = run_cycle(tmp, "2.68");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto v = tipcast_test::read_numeric_csv(tmp / "rec" / "rig.voltage.csv");
  ASSERT_EQ(v.size(), 81001u);  // 1 kHz over 81 s, both ends
  const auto at = [&](double t) {
    const auto k = static_cast<std::size_t>(std::llround(t * 1000));
    EXPECT_NEAR(v[k][0], t, 1e-9);
    return v[k][1];
  };
  // The documented table, at 2.68 V: each level from its start (included) to its end.
  const struct {
    double t, volts;
  } expected[] = {{0.0, 0.0},    {0.999, 0.0},  {1.0, 2.68},   {6.999, 2.68},  {7.0, 0.0},    {9.999, 0.0},
                  {10.0, -2.68}, {15.999, -2.68}, {16.0, 0.0}, {19.0, 1.34},   {23.999, 1.34}, {24.0, 0.0},
                  {26.0, -1.34}, {30.999, -1.34}, {31.0, 0.0}, {33.0, 3.35},   {35.999, 3.35}, {36.0, -3.35},
                  {38.999, -3.35}, {39.0, 0.0},  {39.999, 0.0}, {40.5, 0.0},   {41.0, 2.68},   {50.0, -2.68},
                  {76.0, -3.35}, {80.0, 0.0},   {81.0, 2.68}};
  for (const auto& e : expected) EXPECT_NEAR(at(e.t), e.volts, 1e-12) << "t = " << e.t;
  // Periodic: every sample equals the one 40 s later (the boundaries at whole seconds are
  // left out: there floating-point time may fall either side of the level's start).
  int compared = 0;
  for (std::size_t k = 0; k + 40000 < v.size(); ++k) {
    if (k % 1000 == 0) continue;
    ASSERT_EQ(v[k][1], v[k + 40000][1]) << "t = " << v[k][0];
    ++compared;
  }
  EXPECT_GT(compared, 40000);
  // The same function the predictors use (tipcast/models/drive_cycle.hpp), sample for sample.
  for (std::size_t k = 0; k < v.size(); k += 7) ASSERT_EQ(v[k][1], tipcast::drive_cycle_voltage(v[k][0], 2.68)) << v[k][0];
  // It really drives the platform both ways and brings it back near where it started.
  const auto truth = tipcast_test::read_numeric_csv(tmp / "rec" / "rig.truth.csv");
  const auto base_v = [&](double t) { return truth[static_cast<std::size_t>(std::llround(t * 2000))][5]; };
  const auto base_d = [&](double t) { return truth[static_cast<std::size_t>(std::llround(t * 2000))][4]; };
  EXPECT_GT(base_v(5.0), 0.05);
  EXPECT_LT(base_v(14.0), -0.05);
  EXPECT_GT(base_v(35.5), 0.05);
  EXPECT_LT(base_v(38.5), -0.05);
  EXPECT_GT(base_d(8.0), 0.2);
  EXPECT_LT(std::abs(base_d(40.0)), 0.5 * base_d(8.0)) << "the cycle's volt-seconds forward and back are equal";
}

TEST(RigDriveCycle, CycleLevelsAreMultiplesOfTheVoltage) {
  TempDir tmp;
  const auto r = run_cycle(tmp, "2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto v = tipcast_test::read_numeric_csv(tmp / "rec" / "rig.voltage.csv");
  for (const auto& [t, volts] : std::vector<std::pair<double, double>>{{4, 2}, {13, -2}, {21.5, 1}, {28.5, -1}, {34.5, 2.5}, {37.5, -2.5}}) {
    EXPECT_DOUBLE_EQ(v[static_cast<std::size_t>(t * 1000)][1], volts) << "t = " << t;
  }
}

TEST(RigDriveCycle, CycleWithAVoltageProfileIsRefused) {
  TempDir tmp;
  tipcast_test::write_file(tmp / "both.yaml",
                           "name: both\nclock: fast\nduration: 1\nnodes:\n"
                           "  rig: {kind: rig.mflm, params: {drive: cycle, voltage_profile: [0, 1]}}\n");
  const auto r = run_tipcast({"validate", (tmp / "both.yaml").string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("parameter 'rig.voltage_profile' cannot be used with drive: cycle"), std::string::npos) << r.err;
  tipcast_test::write_file(tmp / "bad.yaml",
                           "name: bad\nclock: fast\nduration: 1\nnodes:\n  rig: {kind: rig.mflm, params: {drive: loop}}\n");
  const auto bad = run_tipcast({"validate", (tmp / "bad.yaml").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("cycle"), std::string::npos) << "names the choices: " << bad.err;
}

}  // namespace
