// The prediction guard (issue 19 part 2: never worse than predicting zero, and honest about
// it): PredictionGuard on synthetic signals (a camera at 30 fps, 0.1 s late; predictions at
// 100 Hz, 0.15 s ahead), and predict.model_based guarded on compare_predictors.yaml.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../fusion/schema_check.hpp"
#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/predict/prediction_guard.hpp"

namespace {

using tipcast::predict::GuardedPrediction;
using tipcast::predict::GuardParams;
using tipcast::predict::PredictionGuard;

constexpr double kPi = std::numbers::pi;
constexpr double kHorizon = 0.15, kLag = 0.1, kFrame = 1.0 / 30, kStep = 0.01;

/// A vibration an AR(2) cannot hold: two tones, 2 Hz (5 mm) and 0.7 Hz (3 mm), m.
double two_tone(double t) { return 0.005 * std::sin(2 * kPi * 2.0 * t) + 0.003 * std::sin(2 * kPi * 0.7 * t + 1.0); }

struct Step {
  double t_target, truth;
  GuardedPrediction out;
};

/// Runs the guard for `duration` s: camera frames of truth(t) (+ camera noise, seeded) reach
/// observe() kLag s after capture; each kStep s the model predicts model(t, t + kHorizon).
std::vector<Step> simulate(PredictionGuard& guard, double duration, const std::function<double(double)>& truth,
                           const std::function<double(double, double)>& model, double camera_noise = 0.0, double model_variance = 0.0) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Step> steps;
  int frame = 0;
  const int n = static_cast<int>(std::lround(duration / kStep));
  for (int i = 0; i <= n; ++i) {
    const double t = i * kStep;
    while (frame * kFrame + kLag <= t + 1e-12) {
      const double tc = frame * kFrame;
      guard.observe(tc, truth(tc) + camera_noise * noise(rng));
      ++frame;
    }
    const double target = t + kHorizon;
    steps.push_back({target, truth(target), guard.guard(t, target, model(t, target), model_variance)});
  }
  return steps;
}

int events(const std::vector<Step>& s, const std::string& text = "") {
  int n = 0;
  for (const auto& x : s) n += x.out.event && x.out.event->find(text) != std::string::npos;
  return n;
}

double rms_error(const std::vector<Step>& s, double from) {
  double e = 0;
  int n = 0;
  for (const auto& x : s) {
    if (x.t_target < from) continue;
    e += (x.out.value - x.truth) * (x.out.value - x.truth);
    ++n;
  }
  return std::sqrt(e / n);
}

double rms_truth(const std::vector<Step>& s, double from) {
  double e = 0;
  int n = 0;
  for (const auto& x : s) {
    if (x.t_target < from) continue;
    e += x.truth * x.truth;
    ++n;
  }
  return std::sqrt(e / n);
}

TEST(PredictionGuard, ARunawayParabolaIsBoundedAndFallsBackWithOneEvent) {
  PredictionGuard guard{GuardParams{}};
  const auto s = simulate(guard, 20.0, two_tone, [](double, double target) { return 0.002 * target * target; });
  // bounded: 3 x the largest |w| seen (8 mm at most) + 5 mm, whatever the parabola reaches (0.8 m)
  for (const auto& x : s) ASSERT_LE(std::abs(x.out.value), 3 * 0.008 + 0.005 + 1e-12) << x.t_target;
  EXPECT_EQ(events(s), 1) << "one change, said once";
  EXPECT_EQ(events(s, "exceeds"), 1);
  EXPECT_TRUE(s.back().out.fallback);
  EXPECT_GT(guard.fallback_share(), 0.8);
  EXPECT_GT(guard.clamped(), 0u);
  EXPECT_LE(rms_error(s, 5.0), rms_truth(s, 5.0)) << "never worse than predicting zero";
}

TEST(PredictionGuard, AGoodModelIsKept) {
  PredictionGuard guard{GuardParams{}};
  // the model knows the truth; the camera frames carry 0.2 mm of noise
  const auto s = simulate(guard, 20.0, two_tone, [](double, double target) { return two_tone(target); }, 0.0002);
  EXPECT_EQ(events(s), 0);
  EXPECT_EQ(guard.fallback_share(), 0.0);
  for (const auto& x : s) ASSERT_EQ(x.out.value, two_tone(x.t_target));
}

TEST(PredictionGuard, ACleanSinusoidTheModelPredictsIsNeverSwitched) {
  PredictionGuard guard{GuardParams{}};
  auto sine = [](double t) { return 0.004 * std::sin(2 * kPi * 2.5 * t); };
  // a model 3 % off in amplitude: the damped oscillation fits a clean sinusoid too, but is no better
  const auto s = simulate(guard, 20.0, sine, [&](double, double target) { return 0.97 * sine(target); });
  EXPECT_EQ(events(s), 0);
  EXPECT_EQ(guard.fallback_share(), 0.0);
}

TEST(PredictionGuard, TheOscillationIsShrunkByItsRecentGainAgainstTheTruths) {
  // The fallback oscillation, run 0.25 s ahead of the newest frame, shrunk toward zero by its
  // least-squares gain over the discounted window. A runaway model is thrown out in both runs.
  const auto ratio = [](const std::function<double(double)>& truth) {
    PredictionGuard guard{GuardParams{}};
    (void)simulate(guard, 20.0, truth, [](double, double target) { return 0.002 * target * target; });
    EXPECT_GT(guard.fallback_share(), 0.8);
    return guard.mse(PredictionGuard::kOscillation) / guard.mse(PredictionGuard::kZero);
  };
  // A 2.5 Hz vibration whose sign flips every 0.25 s (a drive that keeps changing): the
  // oscillation is as often wrong as right. Unshrunk it scored 1.35 times zero's error.
  const double flipping = ratio([](double t) {
    const double sign = static_cast<int>(std::floor(t / 0.25)) % 2 == 0 ? 1.0 : -1.0;
    return 0.004 * sign * std::sin(2 * kPi * 2.5 * t);
  });
  EXPECT_LE(flipping, 1.01);
  // Two tones an AR(2) cannot hold: partly right, it is worth part of itself (unshrunk 0.84).
  EXPECT_LT(ratio(two_tone), 0.75);
}

TEST(PredictionGuard, ItReturnsToTheModelWhenTheModelFitsAgain) {
  PredictionGuard guard{GuardParams{}};
  // wrong sign and twice the size for 6 s, then right
  const auto s = simulate(guard, 20.0, two_tone,
                          [](double t, double target) { return t < 6.0 ? -2 * two_tone(target) : two_tone(target); }, 0.0002);
  EXPECT_EQ(events(s), 2);
  EXPECT_EQ(events(s, "exceeds"), 1);
  EXPECT_EQ(events(s, "predicting with the model"), 1);
  EXPECT_FALSE(s.back().out.fallback);
  EXPECT_EQ(s.back().out.value, two_tone(s.back().t_target));
  EXPECT_LE(rms_error(s, 1.0), rms_truth(s, 1.0));
}

TEST(PredictionGuard, TruthsThatMayNotJudgeTheModelStillBoundItAndSetItsVariance) {
  PredictionGuard guard{GuardParams{}};
  guard.allow_fallback(false);  // what predict.ekf_model_based does without a camera
  const auto s = simulate(guard, 20.0, two_tone, [](double, double target) { return 0.002 * target * target; });
  EXPECT_EQ(events(s), 0);
  EXPECT_EQ(guard.fallback_share(), 0.0);
  for (const auto& x : s) ASSERT_LE(std::abs(x.out.value), 3 * 0.008 + 0.005 + 1e-12) << x.t_target;
  EXPECT_GT(s.back().out.variance, 1e-4) << "the clamped parabola's squared error, not 0";
}

TEST(PredictionGuard, GuardFalseIsTheIdentity) {
  GuardParams p;
  p.enabled = false;
  PredictionGuard guard{p};
  const auto s = simulate(guard, 10.0, two_tone, [](double, double target) { return 0.002 * target * target; }, 0.0, 1e-6);
  for (const auto& x : s) {
    ASSERT_EQ(x.out.value, 0.002 * x.t_target * x.t_target);
    ASSERT_EQ(x.out.variance, 1e-6);
    ASSERT_FALSE(x.out.fallback);
    ASSERT_FALSE(x.out.event);
  }
  const auto nan = guard.guard(1.0, 1.15, std::numeric_limits<double>::quiet_NaN(), 0.0);
  EXPECT_TRUE(std::isnan(nan.value)) << "the thesis's algorithm, exactly";
  EXPECT_EQ(guard.fallback_share(), 0.0);
}

TEST(PredictionGuard, CoverageOfTheIntervalIsHonestWithKnownNoise) {
  PredictionGuard guard{GuardParams{}};
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.001);  // the model is 1 mm off, and says its variance is 0
  const auto s = simulate(guard, 60.0, two_tone, [&](double, double target) { return two_tone(target) + noise(rng); });
  int inside = 0, n = 0;
  for (const auto& x : s) {
    if (x.t_target < 5.0) continue;
    inside += std::abs(x.out.value - x.truth) <= 1.96 * std::sqrt(x.out.variance);
    ++n;
  }
  const double coverage = static_cast<double>(inside) / n;
  EXPECT_GE(coverage, 0.90);
  EXPECT_LE(coverage, 0.98);
}

TEST(PredictionGuard, NonFiniteInputsAreRefusedOrCountedNeverPropagated) {
  PredictionGuard guard{GuardParams{}};
  simulate(guard, 3.0, two_tone, [](double, double target) { return two_tone(target); });
  const auto before = guard.rejected();
  guard.observe(3.0, std::numeric_limits<double>::quiet_NaN());
  guard.observe(std::numeric_limits<double>::infinity(), 0.001);
  EXPECT_EQ(guard.rejected(), before + 2);
  for (const double v : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity()}) {
    const auto a = guard.guard(3.0, 3.15, v, 0.0);
    EXPECT_TRUE(std::isfinite(a.value));
    EXPECT_TRUE(a.fallback) << "a non-finite model value is replaced by a fallback's";
    EXPECT_TRUE(std::isfinite(a.variance));
    const auto b = guard.guard(3.0, 3.15, 0.001, v);
    EXPECT_TRUE(std::isfinite(b.variance));
    EXPECT_GE(b.variance, 0.0);
  }
  EXPECT_EQ(guard.rejected(), before + 2 + 6);
  // A target time that is not a number: refused (counted), the value finite, no hang.
  const auto nan_target = guard.guard(3.0, std::numeric_limits<double>::quiet_NaN(), 0.001, 0.0);
  EXPECT_TRUE(std::isfinite(nan_target.value));
  EXPECT_EQ(guard.rejected(), before + 2 + 6 + 1);
  const auto later = simulate(guard, 3.0, two_tone, [](double, double target) { return two_tone(target); });
  for (const auto& x : later) ASSERT_TRUE(std::isfinite(x.out.value) && std::isfinite(x.out.variance));
}

TEST(PredictionGuard, ParametersAreCheckedAgainstTheirDescription) {
  GuardParams p;
  p.margin = 0.5;  // below 1: the model would be thrown out while better than the fallback
  EXPECT_THROW(PredictionGuard{p}, std::invalid_argument);
}

TEST(PredictionGuardNode, BothThesisPredictorsDeclareTheGuardOnByDefault) {
  for (const char* kind : {"predict.model_based", "predict.ekf_model_based"}) {
    SCOPED_TRACE(kind);
    const tipcast::NodeSpec spec = tipcast_test::schema_of(kind);
    for (const auto& f : tipcast::fields_of<GuardParams>().fields()) {
      SCOPED_TRACE(f.spec.name);
      const tipcast::ParamSpec* p = spec.find_param(f.spec.name);
      ASSERT_NE(p, nullptr);
      EXPECT_EQ(p->default_value, f.spec.default_value);
      EXPECT_EQ(p->runtime, f.spec.runtime);
      EXPECT_EQ(p->group, "prediction guard");
    }
    EXPECT_EQ(spec.find_param("guard")->default_value, tipcast::ParamValue{true});
  }
}

/// model_based holding a 2 Hz, 5 mm vibration the camera sees (voltage 0: the model adds no
/// change) is worse than zero 0.15 s ahead: guarded, it says so once and falls back; with
/// guard: false it is D.13, silent.
TEST(PredictionGuardNode, ModelBasedSaysOnceWhenItFallsBackAndGuardFalseSaysNothing) {
  const int n = 300;  // 6 s at 50 Hz
  const std::string camera = "{t: " + tipcast_test::yaml_list(n, [](int i) { return i * 0.02; }) +
                             ", value: " + tipcast_test::yaml_list(n, [](int i) { return 0.005 * std::sin(2 * kPi * 2.0 * i * 0.02); }) + "}";
  const tipcast_test::Observed o = tipcast_test::run_pipeline(R"(
name: guarded_hold
duration: 6
nodes:
  cam: {kind: test.sequence, params: )" + camera + R"(}
  pred: {kind: predict.model_based, params: {voltage: 0}, inputs: {camera: cam/out}}
  thesis: {kind: predict.model_based, params: {voltage: 0, guard: false}, inputs: {camera: cam/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  int guarded = 0, thesis = 0;
  for (const auto& e : o.events) {
    guarded += e.starts_with("pred: guard: ");
    thesis += e.find("guard") != std::string::npos && e.starts_with("thesis");
  }
  EXPECT_EQ(guarded, 1);
  EXPECT_EQ(thesis, 0);
  const auto& a = o.topic("pred/prediction");
  const auto& b = o.topic("thesis/prediction");
  ASSERT_EQ(a.size(), b.size());
  double err_guarded = 0, err_thesis = 0, truth = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& pa = a[i].as<tipcast::Prediction>();
    const auto& pb = b[i].as<tipcast::Prediction>();
    const double t = tipcast::time_to_seconds(pa.t_target);
    if (t < 3.0 || t > 5.9) continue;
    const double w = 0.005 * std::sin(2 * kPi * 2.0 * t);
    err_guarded += (pa.value - w) * (pa.value - w);
    err_thesis += (pb.value - w) * (pb.value - w);
    truth += w * w;
    EXPECT_EQ(pb.variance, 0.0) << "D.13's variance";
    EXPECT_GT(pa.variance, 0.0) << "the guard's: its recent squared error";
  }
  EXPECT_GT(err_thesis, truth) << "holding the latest frame is worse than zero here";
  EXPECT_LT(err_guarded, truth);
}

/// compare_predictors.yaml, the first 12 s (the step at 1 s and the stop at 11 s).
nlohmann::json compare_predictors(const std::vector<std::string>& sets) {
  tipcast_test::TempDir dir;
  const auto summary = (dir.path() / "s.json").string();
  std::vector<std::string> args{"run", (tipcast_test::source_dir() / "pipelines/thesis/compare_predictors.yaml").string(),
                                "--quiet", "--no-server", "--fast", "--duration", "12", "--summary-json", summary};
  for (const auto& s : sets) {
    args.push_back("--set");
    args.push_back(s);
  }
  const auto r = tipcast_test::run_tipcast(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return nlohmann::json::parse(tipcast_test::read_file(summary))["metrics"];
}

double skill(const nlohmann::json& m, const std::string& node) {
  return m[node]["rmse_m"].get<double>() / m[node]["rms_truth_m"].get<double>();
}

TEST(PredictionGuardNode, ModelBasedGuardedIsNoWorseThanZeroOnComparePredictors) {
  const auto thesis = compare_predictors({});  // the thesis's pipeline: guard false
  const auto guarded = compare_predictors({"mbp.guard=true"});
  EXPECT_GT(skill(thesis, "eval_mbp"), 1.0) << "D.13 as the thesis has it is worse than zero here (what the guard is for)";
  EXPECT_LE(skill(guarded, "eval_mbp"), 1.0);
  EXPECT_FALSE(thesis.contains("mbp")) << "no guard figures with guard: false";
  ASSERT_TRUE(guarded.contains("mbp"));
  EXPECT_GT(guarded["mbp"]["guard_fallback_share"].get<double>(), 0.0);
}

}  // namespace

namespace {

// A model right at rest foresees a start the camera has not shown yet (the truths of the last
// seconds are 0): while it is trusted, the bound's floor is guard_trusted_floor, so the start
// is not cut to guard_floor; the same model found wrong first is cut at once.
TEST(PredictionGuard, AStartATrustedModelForeseesIsNotCutToTheFloor) {
  // At rest until 3 s, then a 20 mm step response (beyond 3 x 0 + 5 mm).
  const auto start = [](double t) { return t < 3.0 ? 0.0 : 0.02 * (1.0 - std::cos(2 * kPi * 2.0 * (t - 3.0)) * std::exp(-(t - 3.0))); };
  GuardParams p;
  PredictionGuard trusted(p);
  const auto right = simulate(trusted, 4.0, start, [&](double, double target) { return start(target); });
  EXPECT_EQ(trusted.clamped(), 0u);
  EXPECT_EQ(events(right), 0);
  for (const auto& s : right) EXPECT_DOUBLE_EQ(s.out.value, start(s.t_target)) << s.t_target;
  // Made before the camera shows the start (target within 0.25 s of it: horizon + lag), the
  // foreseen deflection goes beyond 3 x 0 + guard_floor.
  const auto foreseen = [](const std::vector<Step>& steps) {
    double largest = 0;
    for (const auto& s : steps)
      if (s.t_target >= 3.0 && s.t_target < 3.0 + kHorizon + kLag - 1e-9) largest = std::max(largest, std::abs(s.out.value));
    return largest;
  };
  EXPECT_GT(foreseen(right), p.floor);

  PredictionGuard doubted(p);
  // Wrong at rest (a 3 mm offset, beyond the tolerance): not trusted, so its start is cut.
  const auto wrong = simulate(doubted, 4.0, start, [&](double, double target) { return start(target) + 0.003; });
  EXPECT_GT(doubted.clamped(), 0u);
  EXPECT_LE(foreseen(wrong), p.floor + 1e-12);
}

}  // namespace

namespace {

// reset() forgets the truths and scores (a node whose truths change kind, or whose model
// restarts): a guard that had fallen back predicts with the model again and judges afresh;
// turning the guard off and on again does the same.
TEST(PredictionGuard, ResetAndTurningBackOnJudgeAfresh) {
  GuardParams p;
  PredictionGuard guard(p);
  const auto wrong = simulate(guard, 6.0, two_tone, [](double, double) { return 0.02; });
  ASSERT_TRUE(guard.using_fallback());
  guard.reset();
  EXPECT_FALSE(guard.using_fallback());
  EXPECT_EQ(guard.scored(), 0u);
  const auto g = guard.guard(6.0, 6.15, 0.02, 0.0);
  EXPECT_FALSE(g.fallback);
  EXPECT_DOUBLE_EQ(g.value, 0.02) << "no truths yet: nothing to bound by";

  PredictionGuard toggled(p);
  simulate(toggled, 6.0, two_tone, [](double, double) { return 0.02; });
  ASSERT_TRUE(toggled.using_fallback());
  p.enabled = false;
  toggled.set_params(p);
  p.enabled = true;
  toggled.set_params(p);
  EXPECT_FALSE(toggled.using_fallback());
  EXPECT_EQ(toggled.scored(), 0u);
}

}  // namespace
