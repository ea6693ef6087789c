// The signal.* nodes in pipelines (issue 5): ports and types, time stamps (centred filters
// stamp the middle sample), the lowpass's measured rate and its re-design on a rate change,
// the integrator's reset, the displacement of a known vibration, bad input counted (times
// that repeat or go backwards; NaN never reaches a node, the runtime drops it at publication).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "signal_harness.hpp"

namespace {

using tipcast::Message;
using tipcast::Scalar;
using tipcast::Vector3;
using tipcast_test::ns;

std::string list(const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(17);
  s << "[";
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << "]";
  return s.str();
}

/// A pipeline with test.sequence `src` feeding `node` (kind, params YAML map text).
std::string pipeline(const std::string& type, const std::vector<double>& t, const std::vector<double>& value,
                     const std::string& kind, const std::string& params, double duration,
                     const std::string& extra = {}, const std::vector<double>& t_avail = {}) {
  return std::string("name: t\nduration: ")
      .append(std::to_string(duration))
      .append("\nnodes:\n  src:\n    kind: test.sequence\n    params: {type: ")
      .append(type)
      .append(", t: ")
      .append(list(t))
      .append(", value: ")
      .append(list(value))
      .append(t_avail.empty() ? std::string() : std::string(", t_avail: ").append(list(t_avail)))
      .append("}\n  node:\n    kind: ")
      .append(kind)
      .append("\n    params: ")
      .append(params)
      .append("\n    inputs: {in: src/out}\n")
      .append(extra);
}

TEST(SignalNodes, AccelCalibrationAppliesEq31) {
  // test.sequence vector3 rows are {v, 2v, 3v}.
  const std::string yaml =
      "name: t\nduration: 1\nnodes:\n  src:\n    kind: test.sequence\n"
      "    params: {type: vector3, t: [0.1, 0.2, 0.15, 0.3], t_avail: [0.1, 0.2, 0.2, 0.3], value: [0.5, 0.6, 0.7, 0.8]}\n"
      "  cal:\n    kind: signal.accel_calibration\n    inputs: {raw: src/out}\n";
  const auto obs = signal_test::run(yaml);
  const auto& out = obs.topic("cal/accel");
  ASSERT_EQ(out.size(), 3u);  // the row at 0.15 goes backwards: dropped and counted
  EXPECT_EQ(obs.node("cal").dropped, 1u);
  const auto& a = out[1].as<Vector3>();
  EXPECT_EQ(out[1].t, ns(0.2));
  EXPECT_NEAR(a.x, (0.6 - 0.96885) / 0.43215 * 9.81, 1e-12);
  EXPECT_NEAR(a.y, (1.2 - 1.0187) / 0.4383 * 9.81, 1e-12);
  EXPECT_NEAR(a.z, (1.8 - 1.2715) / 0.4305 * 9.81, 1e-12);
}

TEST(SignalNodes, LowpassMeasuresTheRateAndRedesignsWhenItChanges) {
  // 1 s of a 2 Hz sine at 1 kHz, then 1 s at 500 Hz.
  std::vector<double> t, v;
  for (int k = 0; k < 1000; ++k) t.push_back(k * 0.001);
  for (int k = 0; k < 500; ++k) t.push_back(1.0 + k * 0.002);
  for (double s : t) v.push_back(std::sin(2 * std::numbers::pi * 2 * s));
  const auto obs = signal_test::run(pipeline("scalar", t, v, "signal.lowpass", "{order: 2, cutoff: 20}", 3));
  const auto& out = obs.topic("node/out");
  ASSERT_EQ(out.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) ASSERT_EQ(out[i].t, ns(t[i]));
  // A block of rate_samples intervals straddling the change measures a rate in between, so
  // the change may take two re-designs: the first from 1000 Hz, the last to 500 Hz.
  std::vector<std::string> redesigns;
  for (const auto& e : obs.events) {
    if (e.find("sample rate changed") != std::string::npos) redesigns.push_back(e);
  }
  ASSERT_GE(redesigns.size(), 1u);
  ASSERT_LE(redesigns.size(), 2u);
  EXPECT_NE(redesigns.front().find("from 1000.0"), std::string::npos) << redesigns.front();
  EXPECT_NE(redesigns.back().find("to 500.0"), std::string::npos) << redesigns.back();
  // 2 Hz passes a 20 Hz Butterworth with gain ~1 and a phase lag of about 2 * 0.0707 rad.
  const double lag = std::sqrt(2.0) * 2 / 20 / (2 * std::numbers::pi * 2);
  for (std::size_t i = 400; i < 1000; ++i) {
    ASSERT_NEAR(out[i].as<Scalar>().value, std::sin(2 * std::numbers::pi * 2 * (t[i] - lag)), 0.01) << i;
  }
  for (std::size_t i = 1100; i < t.size(); ++i) {
    ASSERT_NEAR(out[i].as<Scalar>().value, std::sin(2 * std::numbers::pi * 2 * (t[i] - lag)), 0.01) << i;
  }
}

TEST(SignalNodes, LowpassFiltersEachAxisOfAVector3AndStartsSettled) {
  std::vector<double> t, v;
  for (int k = 0; k < 200; ++k) t.push_back(k * 0.001), v.push_back(1.0);
  const auto obs = signal_test::run(pipeline("vector3", t, v, "signal.lowpass", "{type: vector3, cutoff: 10}", 1));
  const auto& out = obs.topic("node/out");
  ASSERT_EQ(out.size(), 200u);
  for (const auto& m : out) {
    const auto& a = m.as<Vector3>();
    ASSERT_NEAR(a.x, 1.0, 1e-12);
    ASSERT_NEAR(a.y, 2.0, 1e-12);
    ASSERT_NEAR(a.z, 3.0, 1e-12);
  }
}

TEST(SignalNodes, CentredFiltersStampTheMiddleSample) {
  std::vector<double> t, v;
  for (int k = 0; k < 30; ++k) t.push_back(0.01 * k), v.push_back(k * k);
  // Savitzky-Golay of order 2 reproduces k^2 at the middle sample, stamped with its time.
  auto obs = signal_test::run(pipeline("scalar", t, v, "signal.savitzky_golay", "{window: 5, point: centred, order: 2}", 1));
  auto out = obs.topic("node/out");
  ASSERT_EQ(out.size(), 26u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].t, ns(t[i + 2]));
    EXPECT_NEAR(out[i].as<Scalar>().value, (i + 2.0) * (i + 2.0), 1e-9);
  }
  // Causal: stamped with the newest sample, the fit extrapolated there (exact too).
  obs = signal_test::run(pipeline("scalar", t, v, "signal.savitzky_golay", "{window: 5, order: 2}", 1));
  out = obs.topic("node/out");
  ASSERT_EQ(out.size(), 26u);
  EXPECT_EQ(out[0].t, ns(t[4]));
  EXPECT_NEAR(out[0].as<Scalar>().value, 16.0, 1e-9);
  // Moving average, centred: the mean of k^2 over k-2..k+2 is k^2 + 2.
  obs = signal_test::run(pipeline("scalar", t, v, "signal.moving_average", "{window: 5, point: centred}", 1));
  out = obs.topic("node/out");
  ASSERT_EQ(out.size(), 26u);
  EXPECT_EQ(out[3].t, ns(t[5]));
  EXPECT_NEAR(out[3].as<Scalar>().value, 27.0, 1e-9);
  // Lowess, centred, on a line gives the line.
  std::vector<double> line;
  for (double s : t) line.push_back(2 - 3 * s);
  obs = signal_test::run(pipeline("scalar", t, line, "signal.lowess", "{window: 7, point: centred, robust_iterations: 2}", 1));
  out = obs.topic("node/out");
  ASSERT_EQ(out.size(), 24u);
  EXPECT_EQ(out[0].t, ns(t[3]));
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_NEAR(out[i].as<Scalar>().value, line[i + 3], 1e-9);
}

TEST(SignalNodes, BadOrderAndParametersAreReported) {
  // Savitzky-Golay order not below the window: a configuration error naming the parameter.
  const std::vector<double> t = {0, 0.1}, v = {1, 2};
  try {
    signal_test::run(pipeline("scalar", t, v, "signal.savitzky_golay", "{window: 3, order: 3}", 1));
    FAIL() << "no configuration error";
  } catch (const tipcast::ConfigurationFailed& e) {
    EXPECT_NE(e.diagnostics().str().find("order"), std::string::npos) << e.diagnostics().str();
  }
  // Repeated and backward times are dropped and counted by every filter.
  const std::vector<double> bt = {0, 0.1, 0.1, 0.05, 0.2, 0.3, 0.4}, bv = {1, 1, 1, 1, 1, 1, 1};
  const std::vector<double> ba = {0, 0.1, 0.1, 0.1, 0.2, 0.3, 0.4};
  for (const char* kind : {"signal.lowpass", "signal.moving_average", "signal.savitzky_golay", "signal.lowess",
                           "signal.walking_bias", "signal.integrator"}) {
    const std::string k = kind;
    const std::string p = k == "signal.lowpass"          ? "{rate_samples: 2, cutoff: 1}"
                          : k == "signal.walking_bias"   ? "{window: 2, step: 1}"
                          : k == "signal.savitzky_golay" ? "{window: 3, order: 1}"
                          : k == "signal.integrator"     ? "{}"
                                                         : "{window: 3}";
    const auto obs = signal_test::run(pipeline("scalar", bt, bv, kind, p, 1, {}, ba));
    EXPECT_EQ(obs.node("node").dropped, 2u) << kind;
    EXPECT_EQ(obs.node("node").errors, 0u) << kind;
  }
}

// Issue 16, item 4: the two dropped samples (one repeated, one going back) are said once,
// as a warning naming the input, by every filter.
TEST(SignalNodes, SamplesOutOfOrderAreSaidOnceByEveryFilter) {
  const std::vector<double> bt = {0, 0.1, 0.1, 0.05, 0.2, 0.3, 0.4}, bv = {1, 1, 1, 1, 1, 1, 1};
  const std::vector<double> ba = {0, 0.1, 0.1, 0.1, 0.2, 0.3, 0.4};
  for (const char* kind : {"signal.lowpass", "signal.moving_average", "signal.savitzky_golay", "signal.lowess",
                           "signal.walking_bias", "signal.integrator"}) {
    const std::string k = kind;
    const std::string p = k == "signal.lowpass"          ? "{rate_samples: 2, cutoff: 1}"
                          : k == "signal.walking_bias"   ? "{window: 2, step: 1}"
                          : k == "signal.savitzky_golay" ? "{window: 3, order: 1}"
                          : k == "signal.integrator"     ? "{}"
                                                         : "{window: 3}";
    const auto obs = signal_test::run(pipeline("scalar", bt, bv, kind, p, 1, {}, ba));
    EXPECT_EQ(obs.node("node").dropped, 2u) << kind;
    EXPECT_EQ(obs.node("node").warnings, 1u) << kind;
    int said = 0;
    for (const auto& e : obs.events)
      said += e == "node: samples not later than the previous one on `in` are dropped (counted in dropped); check the node feeding `in`";
    EXPECT_EQ(said, 1) << kind;
  }
}

TEST(SignalNodes, IntegratorRulesAndReset) {
  std::vector<double> t, v;
  for (int k = 0; k <= 100; ++k) t.push_back(0.01 * k), v.push_back(3 * 0.01 * k * 0.01 * k);  // 3 t^2
  const std::string reset =
      "  rst:\n    kind: test.sequence\n    params: {type: scalar, t: [0.505], value: [10]}\n";
  auto yaml = pipeline("scalar", t, v, "signal.integrator", "{rule: simpson}", 2, reset);
  // Wire the reset input as well.
  yaml.replace(yaml.find("inputs: {in: src/out}"), 21, "inputs: {in: src/out, reset: rst/out}");
  const auto obs = signal_test::run(yaml);
  const auto& out = obs.topic("node/out");
  ASSERT_EQ(out.size(), t.size());
  // Before the reset: t^3 exactly (Simpson is exact for cubics).
  for (int k = 0; k <= 50; ++k) EXPECT_NEAR(out[k].as<Scalar>().value, std::pow(t[k], 3), 1e-12) << k;
  // From the first sample after it (t = 0.51): 10 + t^3 - 0.51^3.
  for (int k = 51; k <= 100; ++k) {
    EXPECT_EQ(out[k].t, ns(t[k]));
    EXPECT_NEAR(out[k].as<Scalar>().value, 10 + std::pow(t[k], 3) - std::pow(0.51, 3), 1e-12) << k;
  }
}

TEST(SignalNodes, WalkingBiasZeroesAQuietStretch) {
  std::vector<double> t, v;
  for (int k = 0; k < 400; ++k) t.push_back(k * 0.001), v.push_back(0.2 + (k % 2 ? 0.01 : -0.01));
  const auto obs = signal_test::run(pipeline("scalar", t, v, "signal.walking_bias", "{window: 100, step: 10}", 1));
  const auto& out = obs.topic("node/out");
  ASSERT_EQ(out.size(), 400u);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].t, ns(t[i]));
  for (std::size_t i = 90; i < out.size(); ++i) EXPECT_EQ(out[i].as<Scalar>().value, 0.0) << i;
  EXPECT_NE(out[10].as<Scalar>().value, 0.0);
}

TEST(SignalNodes, DisplacementOfAKnownVibrationOnAMovingPlatform) {
  // The tip lags by w = A sin(wt) behind a platform moving at v_p = 0.2 t (t < 1), so the
  // accelerometer reads base_a - w'' = 0.2 + A w^2 sin(wt) on x (rows are {x, 2x, 3x}).
  const double A = 0.01, om = 2 * std::numbers::pi * 3, h = 0.0005;
  std::vector<double> t, ax, vt, vv;
  for (int k = 0; k <= 4000; ++k) {
    const double s = k * h;
    t.push_back(s);
    ax.push_back((s < 1 ? 0.2 : 0.0) + A * om * om * std::sin(om * s));
  }
  for (int k = 0; k <= 2000; ++k) {
    const double s = k * 0.001;
    vt.push_back(s);
    vv.push_back(0.2 * std::min(s, 1.0));
  }
  const std::string yaml = std::string("name: t\nduration: 2.5\nnodes:\n")
                               .append("  acc:\n    kind: test.sequence\n    params: {type: vector3, t: ")
                               .append(list(t))
                               .append(", value: ")
                               .append(list(ax))
                               .append("}\n  vel:\n    kind: test.sequence\n    params: {type: scalar, t: ")
                               .append(list(vt))
                               .append(", value: ")
                               .append(list(vv))
                               .append("}\n  disp:\n    kind: signal.displacement\n    params: {mean_window: 0}\n")
                               .append("    inputs: {accel: acc/out, velocity: vel/out}\n");
  const auto obs = signal_test::run(yaml);
  const auto& w = obs.topic("disp/displacement");
  const auto& rate = obs.topic("disp/rate");
  ASSERT_EQ(w.size(), t.size());
  ASSERT_EQ(rate.size(), t.size());
  // The tip starts at rest relative to the base while w' = A om there: the estimate is
  // w - A om t (the unknown initial rate shows as a ramp), within the integration error.
  double worst = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double expect = A * std::sin(om * t[k]) - A * om * t[k];
    worst = std::max(worst, std::fabs(w[k].as<Scalar>().value - expect));
  }
  EXPECT_LT(worst, 3e-4);  // velocity samples held up to 1 ms (0.2 mm/s) over 1 s of ramp
}

TEST(SignalNodes, XcorrDelayEstimatesAKnownDelayAndRetimes) {
  // Reference at 1 kHz; the "camera" at 50 fps delivered 0.08 s after its capture time.
  std::vector<double> rt, rv, ct, ca, cv;
  auto z = [](double s) { return 0.01 * std::sin(2 * std::numbers::pi * 3.3 * s) + 0.003 * std::sin(2 * std::numbers::pi * 7.1 * s); };
  for (int k = 0; k < 6000; ++k) rt.push_back(k * 0.001), rv.push_back(z(k * 0.001));
  for (int k = 0; k < 290; ++k) ct.push_back(0.02 * k), ca.push_back(0.02 * k + 0.08), cv.push_back(z(0.02 * k));
  const std::string yaml = std::string("name: t\nduration: 6\nnodes:\n")
                               .append("  ref:\n    kind: test.sequence\n    params: {type: scalar, t: ")
                               .append(list(rt))
                               .append(", value: ")
                               .append(list(rv))
                               .append("}\n  cam:\n    kind: test.sequence\n    params: {type: scalar, t: ")
                               .append(list(ct))
                               .append(", t_avail: ")
                               .append(list(ca))
                               .append(", value: ")
                               .append(list(cv))
                               .append("}\n  xc:\n    kind: signal.xcorr_delay\n")
                               .append("    inputs: {reference: ref/out, delayed: cam/out}\n");
  const auto obs = signal_test::run(yaml);
  const auto& delay = obs.topic("xc/delay");
  const auto& aligned = obs.topic("xc/aligned");
  ASSERT_FALSE(delay.empty());
  EXPECT_NEAR(delay.back().as<Scalar>().value, 0.08, 5e-4);
  ASSERT_EQ(aligned.size(), ct.size());
  // Before the first estimate the prior 0.097 s is used; after it, the estimate.
  EXPECT_EQ(aligned.front().t, ns(0.08 - 0.097));
  EXPECT_NEAR(tipcast::time_to_seconds(aligned.back().t), ct.back(), 5e-4);
  EXPECT_NEAR(aligned.back().as<Scalar>().value, cv.back(), 1e-15);
  // Nothing published before min_samples (30) camera values.
  EXPECT_GE(delay.front().t, ns(ca[29]));
}

}  // namespace
