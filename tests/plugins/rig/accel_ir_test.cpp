// The rig's tip accelerometer (MMA7260Q) and IR range sensor (GP2Y0A21YK) against the
// thesis's characterisation (issue 4, checks "at rest"; sections 4.1.1, 4.1.4, 5.7.1):
// on the library directly, plus the node's new outputs through the tipcast binary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "tipcast/rig/accelerometer.hpp"
#include "tipcast/rig/ir_range.hpp"
#include "tipcast/rig/mflm_rig.hpp"

namespace {

using tipcast::seconds_to_time;
using tipcast::Time;
using namespace tipcast::rig;

constexpr double kG = 9.81;

struct AccelRun {
  std::vector<std::array<double, 3>> volts;
  std::vector<double> truth_ax;  ///< the tip's absolute acceleration along x, m/s^2
  std::vector<RigTruth> truth;
};

/// The rig with an accelerometer at 11 kHz over [0, span], sampled on the ns grid as the
/// node does.
AccelRun run_accel(double span, std::uint64_t seed, double voltage = 0.0, double step_start = 0.5,
                   const AccelerometerParams& ap = {}, double initial_w = 0.0, bool hold = false) {
  RigParams p;
  MflmRig rig(p, step_voltage(voltage, step_start, 10.0));
  if (initial_w != 0.0) rig.set_tip_deflection(initial_w);
  rig.hold_base(hold);
  Accelerometer acc(ap, seed);
  AccelRun out;
  const auto n = static_cast<std::int64_t>(std::llround(span * ap.rate));
  for (std::int64_t k = 0; k <= n; ++k) {
    const Time t = std::llround(static_cast<double>(k) * 1e9 / ap.rate);
    rig.advance_to(t);
    const RigTruth s = rig.sample(t);
    const auto f = tip_specific_force(s, p.gravity);
    out.volts.push_back(acc.sample(f));
    out.truth_ax.push_back(f[0]);
    out.truth.push_back(s);
  }
  return out;
}

/// Axis i in m/s^2 by equation (3.1) with the Table 4.2 offset and gain.
std::vector<double> to_accel(const AccelRun& r, int i, const AccelerometerParams& ap = {}) {
  std::vector<double> a;
  a.reserve(r.volts.size());
  for (const auto& v : r.volts) a.push_back((v[i] - ap.offset[i]) / ap.gain[i] * kG);
  return a;
}

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()); }

/// Naive double integration (trapezoidal, equation 3.5) of `a` sampled at `rate`.
double double_integrate(const std::vector<double>& a, double rate) {
  double v = 0, x = 0;
  const double h = 1.0 / rate;
  for (std::size_t k = 1; k < a.size(); ++k) {
    const double v1 = v + 0.5 * h * (a[k - 1] + a[k]);
    x += 0.5 * h * (v + v1);
    v = v1;
  }
  return x;
}

TEST(RigAccel, ExpectedNormalRange) {
  EXPECT_NEAR(expected_normal_range(2), 2.0 / std::sqrt(std::numbers::pi), 1e-6);  // E|X1 - X2|
  EXPECT_NEAR(expected_normal_range(10), 3.0775, 1e-3);                             // tables of the range
  EXPECT_GT(expected_normal_range(11000), 7.0);
}

TEST(RigAccel, AtRestNoisePeakToPeakIsTheThesisValue) {
  const AccelRun r = run_accel(14.0, 1);
  const auto ax = to_accel(r, 0);
  // Peak to peak over each second (accel_noise_window), averaged over the 14 s.
  double sum = 0;
  int windows = 0;
  for (std::size_t k0 = 0; k0 + 11000 <= ax.size(); k0 += 11000, ++windows) {
    const auto [lo, hi] = std::minmax_element(ax.begin() + static_cast<long>(k0), ax.begin() + static_cast<long>(k0 + 11000));
    sum += *hi - *lo;
  }
  const double pp = sum / windows;
  const auto [lo, hi] = std::minmax_element(ax.begin(), ax.end());
  std::printf("x noise at rest: p-p %.3f m/s^2 per 1 s window (thesis 3.36), %.3f over 14 s\n", pp, *hi - *lo);
  EXPECT_NEAR(pp, 3.36, 0.2 * 3.36);
}

TEST(RigAccel, AtRestMeansAreTheOffsetsPlusCrossAxisGravity) {
  const AccelerometerParams ap;
  const AccelRun r = run_accel(14.0, 2);
  // z faces gravity: 1 g on z, c_xz g on x and c_yz g on y.
  const double expected[3] = {ap.offset[0] + ap.gain[0] * ap.cross_axis[1], ap.offset[1] + ap.gain[1] * ap.cross_axis[3],
                              ap.offset[2] + ap.gain[2]};
  for (int i = 0; i < 3; ++i) {
    std::vector<double> v;
    for (const auto& s : r.volts) v.push_back(s[i]);
    const double m = mean(v);
    std::printf("axis %c: mean %.5f V, expected %.5f V (offset %.5f)\n", "xyz"[i], m, expected[i], ap.offset[i]);
    EXPECT_NEAR(m, expected[i], 0.003);
  }
}

TEST(RigAccel, NaiveDoubleIntegrationAtRestDriftsByAboutAMetre) {
  // Section 4.1.4: 14 s at rest, integrated twice without treating the walking bias, ended
  // 1.079 m off. Calibrated zero: the offset and the cross-axis gravity (the mean the
  // previous test checks); the drift is then the walking bias and noise, a random number,
  // so the check is on the median |drift| of nine seeds: between 0.2 m and 5 m, the order
  // of a metre.
  const AccelerometerParams ap;
  std::vector<double> drifts;
  for (std::uint64_t seed = 1; seed <= 9; ++seed) {
    const AccelRun r = run_accel(14.0, seed);
    auto ax = to_accel(r, 0);
    for (double& a : ax) a -= ap.cross_axis[1] * kG;
    const double x = double_integrate(ax, ap.rate);
    // The walking bias as the thesis saw it: means of 300 samples.
    double lo = 1e9, hi = -1e9;
    for (std::size_t k0 = 0; k0 + 300 <= ax.size(); k0 += 300) {
      const double m = std::accumulate(ax.begin() + static_cast<long>(k0), ax.begin() + static_cast<long>(k0 + 300), 0.0) / 300.0;
      lo = std::min(lo, m);
      hi = std::max(hi, m);
    }
    std::printf("seed %llu: drift after 14 s %+.3f m, 300-sample means between %+.3f and %+.3f m/s^2\n",
                static_cast<unsigned long long>(seed), x, lo, hi);
    drifts.push_back(std::abs(x));
  }
  std::sort(drifts.begin(), drifts.end());
  const double median = drifts[drifts.size() / 2];
  std::printf("median |drift| %.3f m (thesis 1.079 m)\n", median);
  EXPECT_GT(median, 0.2);
  EXPECT_LT(median, 5.0);
}

/// First-order low-pass at `fc` Hz over a signal sampled at `rate`, both directions
/// (zero phase).
std::vector<double> smooth(std::vector<double> v, double fc, double rate) {
  const double p = std::exp(-2.0 * std::numbers::pi * fc / rate);
  for (int pass = 0; pass < 2; ++pass) {
    double y = v.front();
    for (double& x : v) x = y = p * y + (1.0 - p) * x;
    std::reverse(v.begin(), v.end());
  }
  return v;
}

TEST(RigAccel, MovingTheFilteredXSignalFollowsTheTipAcceleration) {
  const AccelerometerParams ap;
  const AccelRun r = run_accel(6.0, 3, 2.68, 0.5);
  auto ax = to_accel(r, 0);
  for (double& a : ax) a -= ap.cross_axis[1] * kG;
  const auto meas = smooth(ax, 20.0, ap.rate);
  const auto truth = smooth(r.truth_ax, 20.0, ap.rate);
  // Over 0.5 .. 6 s: the start and the vibration after it.
  const std::size_t k0 = 5500;
  double mm = 0, mt = 0;
  const double n = static_cast<double>(meas.size() - k0);
  for (std::size_t k = k0; k < meas.size(); ++k) mm += meas[k] / n, mt += truth[k] / n;
  double sxy = 0, sxx = 0, syy = 0, peak = 0;
  for (std::size_t k = k0; k < meas.size(); ++k) {
    sxy += (meas[k] - mm) * (truth[k] - mt);
    sxx += (meas[k] - mm) * (meas[k] - mm);
    syy += (truth[k] - mt) * (truth[k] - mt);
    peak = std::max(peak, std::abs(truth[k]));
  }
  const double corr = sxy / std::sqrt(sxx * syy);
  std::printf("moving: correlation of filtered x with the truth tip acceleration %.4f (peak %.2f m/s^2)\n", corr, peak);
  EXPECT_GT(peak, 1.0);
  EXPECT_GT(corr, 0.95);
}

TEST(RigAccel, OutputIsQuantisedTo20VOver4096) {
  const AccelRun r = run_accel(2.0, 4, 2.68, 0.5);
  const double lsb = 20.0 / 4096.0;
  std::vector<double> values;
  for (const auto& v : r.volts) {
    for (double x : v) {
      ASSERT_NEAR(x / lsb, std::round(x / lsb), 1e-9) << x;
      values.push_back(x);
    }
  }
  std::sort(values.begin(), values.end());
  values.erase(std::unique(values.begin(), values.end()), values.end());
  double step = 1e9;
  for (std::size_t i = 1; i < values.size(); ++i) step = std::min(step, values[i] - values[i - 1]);
  EXPECT_NEAR(step, lsb, 1e-12);
  Accelerometer acc({}, 1);
  EXPECT_DOUBLE_EQ(acc.lsb(), lsb);
}

TEST(RigAccel, OutputClipsAtTheSupply) {
  // The beam released from 30 cm with the base clamped: about 8 g at the tip, beyond the
  // +-1.5 g part's rails (0 V at -2.2 g, 3.3 V at +5.4 g on x).
  const AccelerometerParams ap;
  const AccelRun r = run_accel(1.0, 5, 0.0, 0.0, ap, 0.3, true);
  const double lsb = 20.0 / 4096.0;
  const double top = std::round(ap.supply / lsb) * lsb;
  double hi = -1, lo = 10, truth_peak = 0;
  int at_top = 0, at_bottom = 0;
  for (std::size_t k = 0; k < r.volts.size(); ++k) {
    const double x = r.volts[k][0];
    hi = std::max(hi, x);
    lo = std::min(lo, x);
    at_top += x == top;
    at_bottom += x == 0.0;
    truth_peak = std::max(truth_peak, std::abs(r.truth_ax[k]));
  }
  std::printf("clipping: truth peak %.1f m/s^2, x between %.5f and %.5f V, %d samples at the top, %d at 0 V\n", truth_peak, lo,
              hi, at_top, at_bottom);
  EXPECT_GT(truth_peak, 6.0 * kG);
  EXPECT_EQ(hi, top);
  EXPECT_EQ(lo, 0.0);
  EXPECT_GT(at_top, 100);
  EXPECT_GT(at_bottom, 100);
}

TEST(RigAccel, SameSeedSameSamplesBitForBit) {
  const AccelRun a = run_accel(1.0, 11, 2.68, 0.2), b = run_accel(1.0, 11, 2.68, 0.2), c = run_accel(1.0, 12, 2.68, 0.2);
  ASSERT_EQ(a.volts.size(), b.volts.size());
  EXPECT_TRUE(a.volts == b.volts);
  EXPECT_FALSE(a.volts == c.volts);
}

TEST(RigAccel, FilterHasTheDatasheetBandwidth) {
  // Noise and bias off: the response to a sine at the cut-off is 1 / sqrt(2) (first order),
  // on x at 350 Hz and on z at 150 Hz.
  AccelerometerParams ap;
  ap.noise_pp = {0, 0, 0};
  ap.bias_std = 0;
  ap.adc_bits = 32;
  ap.cross_axis = {0, 0, 0, 0, 0, 0};
  for (int axis : {0, 2}) {
    Accelerometer acc(ap, 1);
    const double f = ap.bandwidth[axis];
    double peak = 0;
    for (int k = 0; k < 11000; ++k) {
      std::array<double, 3> in = {0, 0, 0};
      in[axis] = 0.5 * kG * std::sin(2.0 * std::numbers::pi * f * k / ap.rate);
      const auto v = acc.sample(in);
      if (k > 5500) peak = std::max(peak, std::abs(v[axis] - ap.offset[axis]) / ap.gain[axis] / 0.5);
    }
    std::printf("axis %c: gain at %.0f Hz %.4f\n", "xyz"[axis], f, peak);
    EXPECT_NEAR(peak, 1.0 / std::sqrt(2.0), 0.02);
  }
}

TEST(RigIr, CurveInvertsToTheTruthDistanceNearTheWorkingPoint) {
  const IrRangeParams ip;
  IrRangeSensor ir(ip, 1);
  // Noise-free: the curve and its inverse.
  for (double d = ip.d_min; d <= ip.d_max; d += 0.01) EXPECT_NEAR(ir.distance_from_voltage(ir.voltage(d)), d, 1e-12);
  EXPECT_NEAR(ir.voltage(0.10), 2.30, 0.05);  // datasheet typical curve
  EXPECT_NEAR(ir.voltage(0.30), 0.92, 0.05);
  // Linear only near the working point: departure from the tangent at the standoff.
  const double d0 = ip.standoff, slope = -ip.curve_a / ((d0 + ip.curve_b) * (d0 + ip.curve_b));
  auto nonlinearity = [&](double dd) {
    return std::abs(ir.voltage(d0 + dd) - ir.voltage(d0) - slope * dd) / std::abs(slope * dd);
  };
  std::printf("IR departure from the tangent: %.1f %% at +-2 cm, %.1f %% at +-8 cm\n",
              100 * std::max(nonlinearity(0.02), nonlinearity(-0.02)), 100 * std::max(nonlinearity(0.08), nonlinearity(-0.08)));
  EXPECT_LT(std::max(nonlinearity(0.02), nonlinearity(-0.02)), 0.12);
  EXPECT_GT(nonlinearity(-0.08), 0.3);
  // On the moving rig at 2.5 kHz: the noisy voltage inverted gives the truth distance.
  RigParams p;
  MflmRig rig(p, step_voltage(2.68, 0.5, 10.0));
  double max_err = 0, max_w = 0;
  int n = 0;
  for (std::int64_t k = 0; k <= 6 * 2500; ++k) {
    const Time t = std::llround(static_cast<double>(k) * 1e9 / ip.rate);
    rig.advance_to(t);
    const RigTruth s = rig.sample(t);
    const double v = ir.sample(s);
    max_w = std::max(max_w, std::abs(s.tip_w));
    if (std::abs(s.tip_w) < 0.02) {
      max_err = std::max(max_err, std::abs(ir.distance_from_voltage(v) - (ip.standoff + s.tip_w)));
      ++n;
    }
  }
  // Noise 5 mV on 5.6 V/m: 0.9 mm standard deviation.
  std::printf("IR: %d samples within 2 cm of rest (tip swing %.1f cm), max distance error %.2f mm\n", n, 100 * max_w, 1e3 * max_err);
  EXPECT_GT(n, 1000);
  EXPECT_LT(max_err, 0.006);
}

// ---- the node's outputs through the tipcast binary ----

using tipcast_test::read_file;
using tipcast_test::run_tipcast;
using tipcast_test::source_dir;
using tipcast_test::TempDir;

tipcast_test::CommandResult run_rig(const std::filesystem::path& dir, std::vector<std::string> extra) {
  std::vector<std::string> args = {"run", (source_dir() / "pipelines/rig_only.yaml").string(), "--quiet", "--duration", "2",
                                   "--record", dir.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_tipcast(args);
}

std::size_t rows(const std::string& text) { return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) - 1; }

TEST(RigAccelNode, AccelAndIrAreRecordedAtTheirRatesDeterministically) {
  TempDir a, b, c;
  ASSERT_EQ(run_rig(a.path(), {"--set", "args.seed=7"}).exit_code, 0);
  ASSERT_EQ(run_rig(b.path(), {"--set", "args.seed=7"}).exit_code, 0);
  const auto r = run_rig(c.path(), {"--set", "args.seed=7", "--set", "rig.accel_rate=5000", "--set", "rig.ir_rate=25000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string accel = read_file(a / "rig.accel.csv"), ir = read_file(a / "rig.ir_tip.csv");
  EXPECT_EQ(rows(accel), 22001u);  // 11 kHz over 2 s, both ends
  EXPECT_EQ(rows(ir), 5001u);
  EXPECT_EQ(rows(read_file(c / "rig.ir_tip.csv")), 50001u);
  EXPECT_EQ(accel, read_file(b / "rig.accel.csv"));
  EXPECT_EQ(ir, read_file(b / "rig.ir_tip.csv"));
  // The sensors draw from their own streams: the encoder's errors do not depend on them.
  EXPECT_EQ(read_file(a / "rig.encoder.csv"), read_file(c / "rig.encoder.csv"));
  std::printf("%s", accel.substr(0, accel.find('\n', accel.find('\n') + 1) + 1).c_str());
}

// ---- rig.linear_track's motion (the KUKA robot of section 3.1.7) ----

/// rig.linear_track alone for 3 s, its truth recorded in `dir`; returns the rows
/// (t, tip_w, tip_w_dot, tip_w_ddot, base_d, base_v, base_a).
std::vector<std::vector<double>> track_truth(const std::filesystem::path& dir, const std::string& params,
                                             tipcast_test::CommandResult* result = nullptr) {
  tipcast_test::write_file(dir / "lt.yaml", "name: lt\nclock: fast\nduration: 3\nnodes:\n  track:\n"
                                            "    kind: rig.linear_track\n    params: {" + params + "}\n"
                                            "record: {topics: [track/truth]}\n");
  const auto r = run_tipcast({"run", (dir / "lt.yaml").string(), "--quiet", "--no-server", "--record", (dir / "rec").string()});
  if (result) *result = r;
  if (r.exit_code != 0) return {};
  return tipcast_test::read_numeric_csv(dir / "rec" / "track.truth.csv");
}

/// Samples whose acceleration is at its largest value (a constant-acceleration plateau).
int at_peak_acceleration(const std::vector<std::vector<double>>& rows) {
  double peak = 0;
  for (const auto& r : rows) peak = std::max(peak, r[6]);
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [&](const auto& r) { return std::abs(r[6] - peak) < 1e-9; }));
}

TEST(RigLinearTrack, SCurveHasNoConstantAccelerationPhaseAtOneMetrePerSecond) {
  // Section 4.1.5: the KUKA at 1 m/s has no constant-acceleration phase, at 2 m/s a short one.
  // s_curve with 10 m/s^2 and 66.7 m/s^3: a plateau only above 10^2 / 66.7 = 1.5 m/s.
  TempDir a, b, c;
  const auto one = track_truth(a.path(), "speed: 1.0, acceleration: 10, profile: s_curve, jerk: 66.7");
  const auto two = track_truth(b.path(), "speed: 2.0, acceleration: 10, profile: s_curve, jerk: 66.7");
  const auto trapezoid = track_truth(c.path(), "speed: 1.0, acceleration: 10");
  ASSERT_FALSE(one.empty());
  ASSERT_FALSE(two.empty());
  ASSERT_FALSE(trapezoid.empty());
  double peak = 0, vmax = 0;
  for (const auto& r : one) peak = std::max(peak, r[6]), vmax = std::max(vmax, r[5]);
  EXPECT_NEAR(peak, std::sqrt(1.0 * 66.7), 0.05);  // the triangle's top, below the 10 m/s^2 limit
  EXPECT_NEAR(vmax, 1.0, 1e-9);
  EXPECT_LE(at_peak_acceleration(one), 1);
  EXPECT_GT(at_peak_acceleration(two), 50);         // 2 / 10 - 10 / 66.7 = 0.05 s at 2 kHz: about 100 samples
  EXPECT_GT(at_peak_acceleration(trapezoid), 150);  // the trapezoid: 0.1 s at 10 m/s^2
  for (const auto* rows : {&one, &two}) {
    EXPECT_NEAR(rows->back()[4], 0.8, 1e-9);  // at rest at the end of the path
    // Position, velocity and acceleration agree (trapezoidal integration at 2 kHz, no jumps).
    for (std::size_t k = 1; k < rows->size(); ++k) {
      const auto &p = (*rows)[k - 1], &q = (*rows)[k];
      const double h = q[0] - p[0];
      ASSERT_NEAR(q[5] - p[5], 0.5 * h * (p[6] + q[6]), 1e-5) << "t " << q[0];
      ASSERT_NEAR(q[4] - p[4], 0.5 * h * (p[5] + q[5]), 1e-8) << "t " << q[0];
    }
  }
}

TEST(RigLinearTrack, TruthCanStopWithTheCarriage) {
  // truth_after_stop: false ends the truth when the carriage stops (start 1 s + 0.8 / 0.5
  // + 0.5 / 2 = 2.85 s) so that a score covers the travel; by default it runs to the end.
  TempDir a, b;
  const auto travel = track_truth(a.path(), "speed: 0.5, truth_after_stop: false");
  const auto run = track_truth(b.path(), "speed: 0.5");
  ASSERT_FALSE(travel.empty());
  ASSERT_FALSE(run.empty());
  EXPECT_NEAR(travel.back()[0], 2.85, 1e-9);
  EXPECT_NEAR(run.back()[0], 3.0, 1e-9);
  EXPECT_EQ(run.size(), 6001u);
  EXPECT_EQ(travel.size(), 5701u);
}

TEST(RigLinearTrack, AnUnreachableSCurveIsAConfigurationError) {
  TempDir a;
  tipcast_test::CommandResult r;
  EXPECT_TRUE(track_truth(a.path(), "speed: 2.0, acceleration: 5, profile: s_curve, jerk: 50", &r).empty());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("jerk"), std::string::npos) << r.err;
}

TEST(RigAccelNode, WrongVectorLengthsAreConfigurationErrors) {
  TempDir tmp;
  const auto r = run_rig(tmp.path(), {"--set", "rig.accel_offset=[1, 2]"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("accel_offset"), std::string::npos) << r.err;
}

}  // namespace
