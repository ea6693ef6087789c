// The rig's later additions (issue 4): the accelerometer tilting with the beam's slope,
// the "jerks" disturbance, webcam frame drops and the long-range IR sensor on the platform.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/rig/ir_range.hpp"
#include "tipcast/rig/mflm_rig.hpp"
#include "tipcast/rig/webcam.hpp"

namespace {

using tipcast::seconds_to_time;
using tipcast::Time;
using namespace tipcast::rig;

std::vector<std::vector<double>> read_csv(const std::filesystem::path& path) { return tipcast_test::read_numeric_csv(path); }

tipcast_test::CommandResult run_rig(const std::filesystem::path& dir, std::vector<std::string> extra) {
  std::vector<std::string> args = {"run", (tipcast_test::source_dir() / "pipelines/rig_only.yaml").string(),
                                   "--quiet", "--no-server", "--record", dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return tipcast_test::run_tipcast(args);
}

TEST(RigTilt, TheTipTiltsWithTheBeamSlopeOfItsFirstMode) {
  RigParams p;
  MflmRig rig(p, step_voltage(0, 0, 0));
  rig.hold_base(true);
  rig.set_tip_deflection(0.05);
  double sum_tw = 0, sum_ww = 0;
  for (Time t = 0; t <= seconds_to_time(2.0); t += 1'000'000) {
    rig.advance_to(t);
    const RigTruth s = rig.sample(t);
    sum_tw += s.tip_tilt * s.tip_w;
    sum_ww += s.tip_w * s.tip_w;
  }
  // Least-squares tilt per deflection: the tip lags (w > 0) when it leans back (tilt < 0).
  // First clamped-free mode: phi'(L) / phi(L) = 1.377 / L (the second mode, a few per cent
  // of the motion here, moves it a little).
  const double ratio = -sum_tw / sum_ww * p.beam_length;
  std::printf("tilt L / deflection: %.3f\n", ratio);
  EXPECT_NEAR(ratio, 1.377, 0.08);
}

TEST(RigTilt, GravityLeaksIntoTheTiltedXAxis) {
  RigTruth s;
  s.base_a = 0.5;
  s.tip_w_ddot = 0.0;
  s.tip_tilt = 0.03;
  const auto f = tip_specific_force(s, 9.81);
  EXPECT_NEAR(f[0], 0.5 * std::cos(0.03) - 9.81 * std::sin(0.03), 1e-12);
  EXPECT_NEAR(f[2], 0.5 * std::sin(0.03) + 9.81 * std::cos(0.03), 1e-12);
  EXPECT_NEAR(f[0] - 0.5, -0.294, 0.001);  // about 0.3 m/s^2 at 1 cm of deflection
  s.tip_tilt = 0.0;
  EXPECT_EQ(tip_specific_force(s, 9.81)[0], 0.5);
}

TEST(RigJerks, AJerkTrainPushesThePlatformBackAndForth) {
  tipcast_test::TempDir tmp;
  const auto r = run_rig(tmp.path(), {"--duration", "4", "--set", "args.voltage=0", "--set",
                                      "rig.disturbances=[{kind: jerks, t: 1, duration: 1, impulse: 0.08, count: 2}]"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto truth = read_csv(tmp / "rig.truth.csv");  // 2 kHz: row i at i / 2000 s
  double forward = 0, backward = 0;
  for (std::size_t i = 2000; i < 3000; ++i) forward = std::max(forward, truth[i][5]);
  for (std::size_t i = 3000; i < 4000; ++i) backward = std::min(backward, truth[i][5]);
  std::printf("jerks: forward %.4f m/s, backward %.4f m/s\n", forward, backward);
  EXPECT_GT(forward, 0.01);    // the first push drives it forward...
  EXPECT_LT(backward, -0.01);  // ... the second, half a second later, back
  for (std::size_t i = 0; i < 2000; ++i) ASSERT_EQ(truth[i][5], 0.0) << "moved before the jerks";
}

TEST(RigJerks, BadJerksAreConfigurationErrors) {
  tipcast_test::TempDir tmp;
  for (const char* bad : {"rig.disturbances=[{kind: jerks, t: 1, duration: 1, impulse: 0.1, count: 0}]",
                          "rig.disturbances=[{kind: jerks, t: 1, duration: 1, impulse: 0.1, count: 2.5}]",
                          "rig.disturbances=[{kind: jerks, t: 1, impulse: 0.1}]"}) {
    const auto r = run_rig(tmp.path(), {"--duration", "1", "--set", bad});
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_TRUE(r.err.find("jerks") != std::string::npos || r.err.find("disturbance") != std::string::npos) << r.err;
  }
}

TEST(RigWebcamDrops, FramesAreLostAtTheConfiguredRateOnly) {
  for (double probability : {0.0, 0.2}) {
    WebcamParams p;
    p.drop_probability = probability;
    Webcam cam(p, 3);
    int dropped = 0;
    const int n = 3000;
    for (int i = 0; i < n; ++i) {
      dropped += cam.next().dropped ? 1 : 0;
      cam.advance();
    }
    if (probability == 0.0) {
      EXPECT_EQ(dropped, 0);
    } else {
      EXPECT_NEAR(static_cast<double>(dropped) / n, probability, 0.03);
    }
  }
}

TEST(RigLongRangeIr, CurveIsTheDatasheetsAndInvertsToTheWallDistance) {
  const IrRangeParams p = long_range_ir_defaults();
  IrRangeSensor ir(p, 1, 4);
  EXPECT_NEAR(ir.voltage(1.0), 2.5, 1e-3);
  EXPECT_NEAR(ir.voltage(5.5), 1.4, 1e-3);
  EXPECT_NEAR(ir.voltage(0.5), ir.voltage(1.0), 1e-12);  // clamped to its 1-5.5 m range
  EXPECT_NEAR(ir.distance_from_voltage(ir.voltage(3.0)), 3.0, 1e-9);
}

TEST(RigLongRangeIr, NodeRecordsThePlatformClosingOnTheWall) {
  tipcast_test::TempDir tmp;
  const auto r = run_rig(tmp.path(), {"--duration", "12"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto ir = read_csv(tmp / "rig.ir_platform.csv");
  const auto truth = read_csv(tmp / "rig.truth.csv");
  ASSERT_EQ(ir.size(), 12u * 60u + 1u);  // 60 Hz, both ends
  const IrRangeSensor model(long_range_ir_defaults(), 1, 4);
  // Mean over the first and the last half second: the wall 4 m ahead, then 4 m minus the run.
  auto mean_distance = [&](std::size_t from, std::size_t to) {
    double sum = 0;
    for (std::size_t i = from; i < to; ++i) sum += model.distance_from_voltage(ir[i][1]);
    return sum / static_cast<double>(to - from);
  };
  EXPECT_NEAR(mean_distance(0, 30), 4.0, 0.1);
  const double travelled = truth.back()[4];
  ASSERT_GT(travelled, 0.8);
  EXPECT_NEAR(mean_distance(ir.size() - 30, ir.size()), 4.0 - travelled, 0.1);
}

}  // namespace
