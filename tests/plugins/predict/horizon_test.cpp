// The predictors' horizon: the sliding forced-response sum equals the naive eq. 5.28 sum,
// the transition is the damped free response, and the model run ahead equals the model
// run step by step (the naive computation the MATLAB code repeats at every sample).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tipcast/models/beam.hpp"
#include "tipcast/predict/horizon.hpp"

namespace {

using namespace tipcast::predict;

TEST(BeamHorizon, SlidingSumEqualsTheNaiveSumEveryStep) {
  BeamHorizonParams p;
  p.kappa = 4.5;
  const BeamHorizon reference(p);
  BeamHorizon sliding(p);
  ASSERT_EQ(sliding.steps(), 150u);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> a(-2.0, 2.0);
  std::deque<double> stream;
  for (int i = 0; i < 20000; ++i) stream.push_back(a(rng));
  sliding.reset(std::deque<double>(stream.begin(), stream.begin() + 150));
  double worst = 0;
  for (std::size_t k = 0; k + 150 < stream.size(); ++k) {
    const std::deque<double> window(stream.begin() + static_cast<std::ptrdiff_t>(k), stream.begin() + static_cast<std::ptrdiff_t>(k + 150));
    const Vec2 naive = reference.naive_forcing(window);
    worst = std::max(worst, (sliding.forcing() - naive).norm() / std::max(1e-12, naive.norm()));
    sliding.advance(stream[k + 150]);
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(BeamHorizon, TransitionIsTheDampedFreeResponse) {
  BeamHorizonParams p;
  p.omega = 12.0;
  p.zeta = 0.02;
  const BeamHorizon h(p);
  const double t = 0.15, wd = p.omega * std::sqrt(1 - p.zeta * p.zeta);
  const Mat2 phi = h.transition(t);
  // w(0) = 1, w'(0) = 0: w(t) = exp(-z w t) (cos(wd t) + z w / wd sin(wd t)).
  const double expected = std::exp(-p.zeta * p.omega * t) * (std::cos(wd * t) + p.zeta * p.omega / wd * std::sin(wd * t));
  EXPECT_NEAR(phi(0, 0), expected, 1e-12);
  // The grid's Phi^j is the same transition.
  Mat2 power = Mat2::Identity();
  for (std::size_t i = 0; i < h.steps(); ++i) power = h.phi() * power;
  EXPECT_LT((power - phi).norm(), 1e-12);
}

TEST(BeamHorizon, ConstantAccelerationSettlesToTheStaticDeflection) {
  BeamHorizonParams p;
  p.horizon = 2.0;
  p.zeta = 0.5;  // settles within the horizon
  const BeamHorizon h(p);
  const Vec2 s = h.naive_forcing(std::deque<double>(h.steps(), 1.0));
  EXPECT_NEAR(s(0), p.kappa / (p.omega * p.omega), 1e-6);
}

TEST(ModelLookahead, RunningAheadEqualsRunningStepByStep) {
  tipcast::models::MflmParams mp;
  auto schedule = [](double t) { return t >= 1.0 && t < 11.0 ? 2.68 : 0.0; };
  ModelLookahead ahead(mp, schedule, 1e-3);
  tipcast::models::MflmModel model(mp);
  for (std::size_t k = 1; k <= 12000; ++k) {
    model.advance(schedule((k - 0.5) * 1e-3), 1e-3);
    if (k % 500 == 0) {
      ASSERT_DOUBLE_EQ(ahead.acceleration(k), model.acceleration()) << k;
      ASSERT_DOUBLE_EQ(ahead.deflection(k), model.state().deflection) << k;
      ahead.forget_before(k);
    }
  }
  EXPECT_THROW(ahead.acceleration(10), std::out_of_range);
}

// Signed voltages (issue 19): the model run ahead of a negative schedule is the mirror of the
// positive one, a measured negative voltage held over the horizon mirrors a positive one, and
// a reversal with no stop between stays bounded by the steady speed's torques.
TEST(ModelLookahead, NegativeScheduleIsTheMirrorOfThePositiveOne) {
  const tipcast::models::MflmParams mp;
  const auto step = [](double v) { return [v](double t) { return t >= 1.0 && t < 11.0 ? v : 0.0; }; };
  ModelLookahead fwd(mp, step(2.68), 1e-3), back(mp, step(-2.68), 1e-3);
  double peak = 0;
  for (std::size_t k = 0; k <= 15000; k += 7) {
    peak = std::max(peak, std::abs(fwd.deflection(k)));
    ASSERT_NEAR(back.acceleration(k), -fwd.acceleration(k), 1e-10) << k;
    ASSERT_NEAR(back.deflection(k), -fwd.deflection(k), 1e-12) << k;
  }
  EXPECT_GT(peak, 1e-4);
  // A held measured voltage: -v from 2 s on mirrors +v.
  ModelLookahead hold_fwd(mp, step(0.0), 1e-3), hold_back(mp, step(0.0), 1e-3);
  hold_fwd.hold_voltage(2000, 3.35);
  hold_back.hold_voltage(2000, -3.35);
  for (std::size_t k = 2000; k <= 6000; k += 50) ASSERT_NEAR(hold_back.deflection(k), -hold_fwd.deflection(k), 1e-12) << k;
  EXPECT_LT(hold_back.acceleration(2100), 0.0);
}

// voltage_lookahead: schedule (issue 19): the measured voltage over the grid step it falls in,
// the planned schedule after it; the held voltage instead ignores the plan.
TEST(ModelLookahead, AMeasuredVoltageThenThePlanFollowsThePlan) {
  const tipcast::models::MflmParams mp;
  const auto plan = [](double t) { return t >= 1.0 && t < 3.0 ? 2.68 : 0.0; };
  ModelLookahead planned_only(mp, plan, 1e-3), measured_then_plan(mp, plan, 1e-3), held(mp, plan, 1e-3);
  // At 0.9 s the platform is at rest and the measured voltage is the plan's 0 V.
  for (std::size_t k = 0; k <= 900; k += 100) {
    ASSERT_EQ(measured_then_plan.deflection(k), planned_only.deflection(k));
    held.deflection(k);
  }
  measured_then_plan.hold_voltage_then(900, 0.0, plan);
  held.hold_voltage(900, 0.0);
  double planned_peak = 0, held_peak = 0;
  for (std::size_t k = 900; k <= 4000; k += 10) {
    ASSERT_EQ(measured_then_plan.deflection(k), planned_only.deflection(k)) << k;
    planned_peak = std::max(planned_peak, std::abs(measured_then_plan.deflection(k)));
    held_peak = std::max(held_peak, std::abs(held.deflection(k)));
  }
  EXPECT_GT(planned_peak, 1e-4) << "the planned start at 1 s is foreseen";
  EXPECT_EQ(held_peak, 0.0) << "0 V held: nothing moves";
  // A measured value other than the plan's holds for its grid step only: the model differs
  // from the plan's run after it, and the plan still starts the platform.
  ModelLookahead off_plan(mp, plan, 1e-3);
  off_plan.deflection(1500);
  off_plan.hold_voltage_then(1500, 2.0, plan);
  EXPECT_NE(off_plan.acceleration(1501), planned_only.acceleration(1501));
  EXPECT_GT(off_plan.acceleration(1600), 0.0);
}

TEST(ModelLookahead, ReversalWithoutStopDoesNotRunAway) {
  const tipcast::models::MflmParams mp;
  const tipcast::models::MflmModel model(mp);
  // Forward at 3.35 V, then a reversal to -3.35 V held over the horizon (a predictor fed
  // the measured voltage), then the schedule's reversal again: bounded, and back at the
  // steady reverse speed's acceleration (0) once settled.
  auto schedule = [](double t) { return t < 5.0 ? 3.35 : -3.35; };
  ModelLookahead ahead(mp, schedule, 1e-3);
  double worst_a = 0, worst_w = 0;
  for (std::size_t k = 0; k <= 60000; k += 3) {
    worst_a = std::max(worst_a, std::abs(ahead.acceleration(k)));
    worst_w = std::max(worst_w, std::abs(ahead.deflection(k)));
    ahead.forget_before(k);
  }
  const double w_top = model.steady_velocity(3.35) / mp.vehicle.wheel_radius;
  const double a_max = (mp.motor.ki * 2 * 3.35 / mp.motor.resistance + mp.motor.viscous * w_top + model.load_torque()) /
                       model.total_inertia() * mp.vehicle.wheel_radius;
  EXPECT_LE(worst_a, a_max);
  // The static deflection of that acceleration, twice for the overshoot of a step.
  EXPECT_LE(worst_w, 2.0 * a_max * model.beam_forcing_mass() / model.beam_stiffness());
  EXPECT_NEAR(ahead.acceleration(60000), 0.0, 1e-4);
}

TEST(D12Frequency, InterpolatesTheTable) {
  EXPECT_NEAR(tipcast::models::d12_natural_frequency(0.107), 16.0719862410149994, 1e-12);
  EXPECT_NEAR(tipcast::models::d12_natural_frequency(0.147), 10.98, 1e-12);
  const double mid = tipcast::models::d12_natural_frequency(0.112);
  EXPECT_LT(mid, 16.08);
  EXPECT_GT(mid, 14.16);
}

}  // namespace
