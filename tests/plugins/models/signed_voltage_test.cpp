// Signed voltages (issue 19, part 4): driving backwards is the mirror of driving forwards in
// the thesis's model (eq. 3.48 with D.11's load torque resisting the motion, whatever the
// voltage's sign), and a reversal with no stop between does not run away.
//
// The model has no direction-dependent physics (the load torque is evaluated at D.11's
// a_load in the direction of travel, the motor is symmetric), so the mirror is exact up to
// rounding; the rig (rig.mflm) has the same symmetric rolling resistance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "tipcast/models/drive_cycle.hpp"
#include "tipcast/models/mflm_model.hpp"
#include "tipcast/models/voltage_schedule.hpp"

namespace models = tipcast::models;

namespace {

struct Sample {
  double velocity, acceleration, position, deflection, current;
};

/// The model driven by `voltage(t)` in 1 ms steps for `seconds`, one sample per step.
template <class Voltage>
std::vector<Sample> run(const models::MflmParams& p, Voltage&& voltage, double seconds) {
  models::MflmModel m(p);
  std::vector<Sample> out;
  const int n = static_cast<int>(std::lround(seconds / 1e-3));
  for (int k = 1; k <= n; ++k) {
    m.advance(voltage((k - 0.5) * 1e-3), 1e-3);
    out.push_back({m.velocity(), m.acceleration(), m.state().position, m.state().deflection, m.state().current});
  }
  return out;
}

models::MflmParams with_payload(double payload) {
  models::MflmParams p;
  p.beam.payload = payload;
  return p;
}

}  // namespace

TEST(SignedVoltage, NegativeStepIsTheMirrorOfThePositiveOne) {
  for (const double payload : {0.0, 0.05}) {
    for (const double volts : {0.67, 1.34, 2.68, 3.35}) {
      SCOPED_TRACE(testing::Message() << volts << " V, payload " << payload);
      const auto step = [](double v) { return [v](double t) { return t >= 1.0 && t < 11.0 ? v : 0.0; }; };
      const auto fwd = run(with_payload(payload), step(volts), 20.0);
      const auto back = run(with_payload(payload), step(-volts), 20.0);
      double peak_v = 0, peak_w = 0, worst_v = 0, worst_w = 0, worst_d = 0, worst_a = 0;
      for (std::size_t k = 0; k < fwd.size(); ++k) {
        peak_v = std::max(peak_v, std::abs(fwd[k].velocity));
        peak_w = std::max(peak_w, std::abs(fwd[k].deflection));
        worst_v = std::max(worst_v, std::abs(fwd[k].velocity + back[k].velocity));
        worst_a = std::max(worst_a, std::abs(fwd[k].acceleration + back[k].acceleration));
        worst_d = std::max(worst_d, std::abs(fwd[k].position + back[k].position));
        worst_w = std::max(worst_w, std::abs(fwd[k].deflection + back[k].deflection));
      }
      // The forward run moves (except inside the dead zone) and the backward one mirrors it.
      if (volts > 1.0) {
        EXPECT_GT(peak_v, 0.02);
        EXPECT_GT(peak_w, 1e-4);
        EXPECT_LT(back[10000].position, -0.05);
      }
      EXPECT_LE(worst_v, 1e-12);
      EXPECT_LE(worst_a, 1e-10);
      EXPECT_LE(worst_d, 1e-12);
      EXPECT_LE(worst_w, 1e-12);
      EXPECT_EQ(run(with_payload(payload), step(-volts), 20.0).back().velocity, 0.0) << "stopped at the end";
      const models::MflmModel model(with_payload(payload));
      EXPECT_EQ(model.steady_velocity(-volts), -model.steady_velocity(volts));
    }
  }
}

TEST(SignedVoltage, ReversalWithoutStopSettlesOnTheReverseSpeedAndStops) {
  // 3.35 V for 30 s, then -3.35 V for 30 s with no stop between (the drive cycle's 36 s
  // reversal, held until the speed settles: the time constant is about 5.4 s), then 0 V.
  const models::MflmParams p;
  const double v = 3.35;
  const auto schedule = [v](double t) { return t < 30.0 ? v : t < 60.0 ? -v : 0.0; };
  const auto trace = run(p, schedule, 90.0);
  const models::MflmModel model(p);
  const double steady = model.steady_velocity(v);
  ASSERT_GT(steady, 0.1);
  double top = 0, worst_a = 0;
  for (const auto& s : trace) {
    top = std::max(top, std::abs(s.velocity));
    worst_a = std::max(worst_a, std::abs(s.acceleration));
    ASSERT_TRUE(std::isfinite(s.velocity) && std::isfinite(s.deflection));
  }
  // Never faster than the steady speed (a first-order-like approach from either side), the
  // reverse speed reached, then the platform stops and stays stopped.
  EXPECT_LE(top, steady * (1 + 1e-9));
  EXPECT_NEAR(trace[29999].velocity, steady, 0.01 * steady);
  EXPECT_NEAR(trace[59999].velocity, -steady, 0.01 * steady);
  EXPECT_EQ(trace.back().velocity, 0.0);
  EXPECT_EQ(trace.back().acceleration, 0.0);
  EXPECT_EQ(trace[trace.size() - 1000].position, trace.back().position) << "parked";
  // The acceleration at the reversal is bounded by the torques at hand: the current at most
  // 2V/R (the voltage against the back-emf), the viscous torque at the steady speed, T.
  const double w_top = steady / p.vehicle.wheel_radius;
  const double a_max = (p.motor.ki * 2 * v / p.motor.resistance + p.motor.viscous * w_top + model.load_torque()) /
                       model.total_inertia() * p.vehicle.wheel_radius;
  EXPECT_LE(worst_a, a_max);
}

TEST(SignedVoltage, DriveCycleOfNegativeVoltageIsTheMirror) {
  // The cycle's volt-seconds balance; the model driven by the cycle of -2.68 V (reverse
  // first: stops, reversals, a reversal with no stop) mirrors the cycle of 2.68 V, stays
  // bounded by the steady speed of the cycle's fastest level, and is finite throughout.
  const models::VoltageSchedule cycle{2.68, 1.0, 10.0, "cycle"}, reverse{-2.68, 1.0, 10.0, "cycle"};
  double volt_seconds = 0;
  for (int k = 0; k < 40000; ++k) volt_seconds += cycle.at((k + 0.5) * 1e-3) * 1e-3;
  EXPECT_NEAR(volt_seconds, 0.0, 1e-9);
  const auto fwd = run(models::MflmParams{}, cycle.voltage_function(), 80.0);
  const auto back = run(models::MflmParams{}, reverse.voltage_function(), 80.0);
  const double top = models::MflmModel{}.steady_velocity(1.25 * 2.68);
  double reach = 0, worst = 0;
  for (std::size_t k = 0; k < fwd.size(); ++k) {
    ASSERT_TRUE(std::isfinite(back[k].velocity) && std::isfinite(back[k].deflection)) << k;
    reach = std::max(reach, std::abs(back[k].position));
    EXPECT_LE(std::abs(back[k].velocity), top) << k;
    worst = std::max({worst, std::abs(fwd[k].velocity + back[k].velocity), std::abs(fwd[k].deflection + back[k].deflection)});
  }
  EXPECT_GT(reach, 0.3);
  EXPECT_LE(worst, 1e-12);
  // A negative step schedule is the mirror of the positive one.
  const models::VoltageSchedule fwd_step{2.68, 1.0, 10.0, "step"}, back_step{-2.68, 1.0, 10.0, "step"};
  for (double t = 0; t < 12; t += 0.25) EXPECT_EQ(back_step.at(t), -fwd_step.at(t)) << t;
}
