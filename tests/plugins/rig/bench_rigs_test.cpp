// The bench rigs of issue 4 through the tipcast binary: rig.beam_bench (the clamped beam
// released from a tip deflection, thesis section 5.5 / results 6.1) and rig.linear_track
// (the accelerometer on the KUKA robot's straight path, section 3.1.7), via their
// pipelines in pipelines/thesis/.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

using Table = std::vector<std::vector<double>>;

/// Numeric CSV without its header (cells that are not numbers read as 0).
Table read_csv(const std::filesystem::path& path) {
  std::istringstream in(read_file(path));
  std::string line;
  std::getline(in, line);
  Table rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::istringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) {
      try {
        row.push_back(std::stod(cell));
      } catch (const std::exception&) {
        row.push_back(0.0);
      }
    }
    rows.push_back(row);
  }
  return rows;
}

tipcast_test::CommandResult run(const std::string& pipeline, const std::filesystem::path& dir, const std::string& duration,
                                std::vector<std::string> extra) {
  std::vector<std::string> args = {"run",      (source_dir() / "pipelines/thesis" / pipeline).string(),
                                   "--quiet",  "--no-server",
                                   "--duration", duration,
                                   "--record", dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_tipcast(args);
}

struct Vibration {
  double omega = 0.0;  ///< from the zero crossings of tip_w, rad/s
  double zeta = 0.0;   ///< from the first and last positive peaks
  std::size_t peaks = 0;
};

Vibration analyse(const Table& truth) {
  std::vector<double> crossings, peaks;
  for (std::size_t k = 1; k < truth.size(); ++k) {
    const double w0 = truth[k - 1][1], w1 = truth[k][1];
    if ((w0 > 0) != (w1 > 0)) crossings.push_back(truth[k - 1][0] + (truth[k][0] - truth[k - 1][0]) * w0 / (w0 - w1));
    if (k + 1 < truth.size() && w1 > 0 && w1 >= w0 && w1 > truth[k + 1][1]) peaks.push_back(w1);
  }
  Vibration v;
  if (crossings.size() < 2 || peaks.size() < 3) return v;
  v.omega = std::numbers::pi * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
  // From the second peak on (the release's first is a half period of the static shape).
  const std::size_t n = peaks.size() - 2;
  v.zeta = std::log(peaks[1] / peaks[1 + n]) / (2.0 * std::numbers::pi * static_cast<double>(n));
  v.peaks = peaks.size();
  return v;
}

TEST(RigBeamBench, FreeVibrationHasTheCalibratedFrequencyAndDampingForEachPayload) {
  const double payloads[] = {0.0, 0.03, 0.06};
  const double d12[] = {16.0719862410150, 11.789484150148837, 9.6843890106713};  // Appendix D.12, rad/s
  for (int i = 0; i < 3; ++i) {
    TempDir tmp;
    const auto r = run("beam_bench.yaml", tmp.path(), "4", {"--set", "args.payload=" + std::to_string(payloads[i])});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Table truth = read_csv(tmp / "bench.truth.csv");
    ASSERT_EQ(truth.size(), 8001u);
    EXPECT_NEAR(truth[0][1], 0.08, 1e-12);
    EXPECT_EQ(truth[100][4], 0.0);  // the base does not move
    const Vibration v = analyse(truth);
    std::printf("payload %.2f kg, released at 8 cm: first mode %.3f rad/s (D.12 %.3f), damping ratio %.5f over %zu peaks\n",
                payloads[i], v.omega, d12[i], v.zeta, v.peaks);
    EXPECT_NEAR(v.omega, d12[i], 0.02 * d12[i]) << payloads[i];
    EXPECT_NEAR(v.zeta, 0.0135, 0.0015) << payloads[i];
  }
}

TEST(RigBeamBench, FrequencyAtSmallAmplitudeIsHigherThanAt8cm) {
  TempDir small, large;
  ASSERT_EQ(run("beam_bench.yaml", small.path(), "2", {"--set", "args.deflection=0.01"}).exit_code, 0);
  ASSERT_EQ(run("beam_bench.yaml", large.path(), "2", {}).exit_code, 0);
  const double ws = analyse(read_csv(small / "bench.truth.csv")).omega;
  const double wl = analyse(read_csv(large / "bench.truth.csv")).omega;
  std::printf("first mode released at 1 cm %.3f rad/s, at 8 cm %.3f rad/s\n", ws, wl);
  EXPECT_GT(ws, wl * 1.005);
  EXPECT_LT(ws, wl * 1.06);
}

TEST(RigBeamBench, CameraSpotAndIrSensorFollowTheTip) {
  TempDir tmp;
  const auto r = run("beam_bench.yaml", tmp.path(), "2", {"--set", "args.deflection=0.04"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table truth = read_csv(tmp / "bench.truth.csv");
  auto w_at = [&](double t) {  // truth is at 2 kHz from 0
    const auto k = std::min<std::size_t>(static_cast<std::size_t>(t * 2000.0), truth.size() - 2);
    const double a = (t - truth[k][0]) / (truth[k + 1][0] - truth[k][0]);
    return truth[k][1] + a * (truth[k + 1][1] - truth[k][1]);
  };
  std::istringstream csv(read_file(tmp / "bench.camera.csv"));
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line, "t,t_avail,file");
  std::vector<double> errors;
  double col_min = 1e9, col_max = -1e9;
  while (std::getline(csv, line)) {
    std::istringstream row(line);
    std::string t, avail, file;
    std::getline(row, t, ',');
    std::getline(row, avail, ',');
    std::getline(row, file, ',');
    const cv::Mat frame = cv::imread((tmp / file).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(frame.type(), CV_8U);
    cv::Mat lit;
    cv::threshold(frame, lit, 24, 0, cv::THRESH_TOZERO);
    const cv::Moments m = cv::moments(lit);
    ASSERT_GT(m.m00, 0.0) << file;
    const double col = m.m10 / m.m00, expected = 215.0 - w_at(std::stod(t)) * 2602.0;
    errors.push_back(std::abs(col - expected));
    col_min = std::min(col_min, col);
    col_max = std::max(col_max, col);
  }
  ASSERT_GE(errors.size(), 100u);
  std::sort(errors.begin(), errors.end());
  std::printf("camera: %zu frames, spot columns %.1f to %.1f px, |centroid - (x_rest - w 2602)| median %.3f px, max %.3f px\n",
              errors.size(), col_min, col_max, errors[errors.size() / 2], errors.back());
  EXPECT_GT(col_max - col_min, 150.0);  // 4 cm each way: about 208 px
  EXPECT_LT(errors[errors.size() / 2], 0.5);
  EXPECT_LT(errors.back(), 2.0);
  // IR: the curve V = a / (d + b) inverted gives the tip's distance, standoff + w.
  const Table ir = read_csv(tmp / "bench.ir_tip.csv");
  double sq = 0.0;
  for (const auto& row : ir) {
    const double d = 0.307 / row[1] - 0.0333;
    sq += std::pow(d - 0.20 - w_at(row[0]), 2);
  }
  const double rms = std::sqrt(sq / static_cast<double>(ir.size()));
  std::printf("IR: %zu samples, rms distance error %.4f m\n", ir.size(), rms);
  EXPECT_LT(rms, 0.005);
}

TEST(RigBeamBench, SameSeedSameRecordingDifferentSeedDifferentSensorNoise) {
  TempDir a, b, c;
  ASSERT_EQ(run("beam_bench.yaml", a.path(), "1", {"--set", "args.seed=5"}).exit_code, 0);
  ASSERT_EQ(run("beam_bench.yaml", b.path(), "1", {"--set", "args.seed=5"}).exit_code, 0);
  ASSERT_EQ(run("beam_bench.yaml", c.path(), "1", {"--set", "args.seed=6"}).exit_code, 0);
  auto ta = tipcast_test::read_tree(a.path()), tb = tipcast_test::read_tree(b.path());
  ta.erase("meta.yaml");
  tb.erase("meta.yaml");
  EXPECT_EQ(ta, tb);
  EXPECT_EQ(read_file(a / "bench.truth.csv"), read_file(c / "bench.truth.csv"));  // the beam has no randomness
  EXPECT_NE(read_file(a / "bench.ir_tip.csv"), read_file(c / "bench.ir_tip.csv"));
}

TEST(RigBeamBench, BadParametersAreConfigurationErrors) {
  TempDir tmp;
  const auto r = run("beam_bench.yaml", tmp.path(), "1", {"--set", "args.deflection=0.3"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("initial_deflection"), std::string::npos) << r.err;
  EXPECT_EQ(run("beam_bench.yaml", tmp.path(), "1", {"--set", "args.payload=-0.01"}).exit_code, 2);
}

TEST(RigLinearTrack, TruthCoversThePathAtTheSetSpeed) {
  for (const double speed : {0.25, 1.0}) {
    TempDir tmp;
    const auto r = run("linear_track.yaml", tmp.path(), "5", {"--set", "args.speed=" + std::to_string(speed)});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const Table truth = read_csv(tmp / "track.truth.csv");
    ASSERT_EQ(truth.size(), 10001u);
    EXPECT_EQ(truth[0][4], 0.0);
    EXPECT_EQ(truth[1999][4], 0.0);  // at rest until 1 s
    EXPECT_NEAR(truth.back()[4], 0.8, 1e-9);
    EXPECT_EQ(truth.back()[5], 0.0);
    double vmax = 0.0;
    for (const auto& row : truth) {
      vmax = std::max(vmax, row[5]);
      EXPECT_EQ(row[1], 0.0);
    }
    // Cruise from position: over the middle of the path, 0.3 to 0.5 m (at 1 m/s and
    // 2 m/s^2 the speed-up takes the first 0.25 m).
    std::size_t i0 = 0, i1 = 0;
    while (truth[i0][4] < 0.3) ++i0;
    i1 = i0;
    while (truth[i1][4] < 0.5) ++i1;
    const double cruise = (truth[i1][4] - truth[i0][4]) / (truth[i1][0] - truth[i0][0]);
    std::printf("speed %.2f m/s: cruise %.5f m/s, max %.5f m/s, end at %.6f m\n", speed, cruise, vmax, truth.back()[4]);
    EXPECT_NEAR(cruise, speed, 0.01 * speed);
    EXPECT_NEAR(vmax, speed, 0.01 * speed);
  }
}

/// Max |integrated de-offset accelerometer x - truth velocity| over the run (rest before
/// 1 s gives the offset).
double integration_error(const std::filesystem::path& dir, double* final_error) {
  const Table accel = read_csv(dir / "track.accel.csv");
  const Table truth = read_csv(dir / "track.truth.csv");
  double offset = 0.0;
  std::size_t n = 0;
  while (accel[n][0] < 1.0) offset += accel[n++][1];
  offset /= static_cast<double>(n);
  const double gain = 0.43215, g = 9.81, dt = 1.0 / 11000.0;
  double v = 0.0, max_err = 0.0;
  std::size_t k = 0;
  for (std::size_t i = n; i < accel.size(); ++i) {
    v += (accel[i][1] - offset) / gain * g * dt;
    while (k < truth.size() && truth[k][0] <= accel[i][0]) {
      if (truth[k][0] >= 1.0) {
        const double e = std::abs(v - truth[k][5]);
        max_err = std::max(max_err, e);
        *final_error = e;
      }
      ++k;
    }
  }
  return max_err;
}

TEST(RigLinearTrack, AccelerometerIntegratesToTheTruthVelocity) {
  // 0.25 m/s: 1 s at rest, 3.45 s on the path, to 4.5 s.
  TempDir clean, dflt;
  ASSERT_EQ(run("linear_track.yaml", clean.path(), "4.5", {"--set", "track.accel_bias_std=0"}).exit_code, 0);
  ASSERT_EQ(run("linear_track.yaml", dflt.path(), "4.5", {}).exit_code, 0);
  double end_clean = 0, end_dflt = 0;
  const double max_clean = integration_error(clean.path(), &end_clean);
  const double max_dflt = integration_error(dflt.path(), &end_dflt);
  std::printf("integrated x vs truth velocity over 3.5 s: no bias walk max %.4f m/s (end %.4f); default max %.4f m/s (end %.4f)\n",
              max_clean, end_clean, max_dflt, end_dflt);
  // White noise and quantisation only: within 2 cm/s of a 25 cm/s run.
  EXPECT_LT(max_clean, 0.02);
  // With the walking bias (0.05 m/s^2 sd, 0.4 s) the offset taken at rest is off by the
  // bias's drift: a few tenths of a m/s^2 over a few seconds at most.
  EXPECT_LT(max_dflt, 0.25);
}

TEST(RigLinearTrack, SameSeedSameRecordingDifferentSeedDifferentNoise) {
  TempDir a, b, c;
  ASSERT_EQ(run("linear_track.yaml", a.path(), "2", {"--set", "args.seed=5"}).exit_code, 0);
  ASSERT_EQ(run("linear_track.yaml", b.path(), "2", {"--set", "args.seed=5"}).exit_code, 0);
  ASSERT_EQ(run("linear_track.yaml", c.path(), "2", {"--set", "args.seed=6"}).exit_code, 0);
  for (const char* f : {"track.accel.csv", "track.truth.csv"}) EXPECT_EQ(read_file(a / f), read_file(b / f)) << f;
  EXPECT_EQ(read_file(a / "track.truth.csv"), read_file(c / "track.truth.csv"));
  EXPECT_NE(read_file(a / "track.accel.csv"), read_file(c / "track.accel.csv"));
}

TEST(RigLinearTrack, BadParametersAreConfigurationErrors) {
  TempDir tmp;
  auto r = run("linear_track.yaml", tmp.path(), "1", {"--set", "args.speed=0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("speed"), std::string::npos) << r.err;
  // 2 m/s needs 5 m/s^2 to be reached within 0.8 m; the default is 2.
  r = run("linear_track.yaml", tmp.path(), "1", {"--set", "args.speed=2"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("acceleration"), std::string::npos) << r.err;
  EXPECT_EQ(run("linear_track.yaml", tmp.path(), "1", {"--set", "args.speed=2", "--set", "track.acceleration=5"}).exit_code, 0);
}

}  // namespace
