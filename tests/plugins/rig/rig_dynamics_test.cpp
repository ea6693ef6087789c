// The rig's truth dynamics against the thesis's measurements (issue 4, checks on the
// platform and the beam), on the library directly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "tipcast/rig/mflm_rig.hpp"

namespace {

using tipcast::seconds_to_time;
using tipcast::Time;
using tipcast::time_to_seconds;
using namespace tipcast::rig;

/// Mean platform speed over [t0, t1) of a step of `v` volts from 1 s.
double mean_speed(double v, double payload, double t0, double t1) {
  RigParams p;
  p.payload = payload;
  MflmRig rig(p, step_voltage(v, 1.0, 10.0));
  double sum = 0;
  int n = 0;
  for (Time t = 0; t <= seconds_to_time(t1); t += 1'000'000) {
    rig.advance_to(t);
    if (time_to_seconds(t) >= t0) {
      sum += rig.sample(t).base_v;
      ++n;
    }
  }
  return sum / n;
}

struct FreeVibration {
  double omega;  ///< from zero crossings, rad/s
  std::vector<double> peaks;
};

/// Beam released from tip deflection w0 with the base held; crossings over [0, span].
FreeVibration free_vibration(double payload, double w0, double span) {
  RigParams p;
  p.payload = payload;
  MflmRig rig(p, step_voltage(0, 0, 0));
  rig.hold_base(true);
  rig.set_tip_deflection(w0);
  std::vector<double> crossings;
  FreeVibration out{};
  double prev = w0, prev_t = 0, prev_dot = 0;
  for (Time t = 0; t <= seconds_to_time(span); t += 100'000) {
    rig.advance_to(t);
    const RigTruth s = rig.sample(t);
    const double ts = time_to_seconds(t);
    if (t > 0 && (prev > 0) != (s.tip_w > 0)) crossings.push_back(prev_t + (ts - prev_t) * prev / (prev - s.tip_w));
    if (t > 0 && prev_dot > 0 && s.tip_w_dot <= 0) out.peaks.push_back(s.tip_w);
    prev = s.tip_w;
    prev_t = ts;
    prev_dot = s.tip_w_dot;
  }
  // Successive crossings are half a period apart.
  out.omega = std::numbers::pi * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
  return out;
}

TEST(RigDynamics, IntegrationStepConvergesAgainstAFinerStep) {
  RigParams coarse;
  coarse.payload = 0.02;
  RigParams fine = coarse;
  fine.step = 10e-6;
  const std::vector<Disturbance> halt = {{Disturbance::Kind::halt, 5.0, 1.0, 0.0}};
  MflmRig a(coarse, step_voltage(2.68, 1.0, 10.0), halt), b(fine, step_voltage(2.68, 1.0, 10.0), halt);
  double max_dw = 0, max_w = 0, max_dv = 0, max_di = 0;
  for (Time t = 0; t <= seconds_to_time(8); t += 500'000) {
    a.advance_to(t);
    b.advance_to(t);
    const RigTruth x = a.sample(t), y = b.sample(t);
    max_dw = std::max(max_dw, std::abs(x.tip_w - y.tip_w));
    max_w = std::max(max_w, std::abs(x.tip_w));
    max_dv = std::max(max_dv, std::abs(x.base_v - y.base_v));
    max_di = std::max(max_di, std::abs(x.current - y.current));
  }
  std::printf("%.0f us vs 10 us: max |dw| %.3g m (max |w| %.3g m), max |dv| %.3g m/s, max |di| %.3g A\n", coarse.step * 1e6, max_dw, max_w, max_dv,
              max_di);
  EXPECT_GT(max_w, 0.003);
  EXPECT_LT(max_dw, 1e-3 * max_w);
  EXPECT_LT(max_dv, 1e-4);
  EXPECT_LT(max_di, 1e-3);
}

TEST(RigDynamics, SteadySpeedRisesWithVoltageWithinTheThesisRange) {
  double previous = 0.0;
  for (double v : {1.34, 2.01, 2.68, 3.35}) {
    const double speed = mean_speed(v, 0.0, 3.0, 5.0);
    std::printf("%.2f V: %.4f m/s\n", v, speed);
    EXPECT_GT(speed, previous + 0.02) << v;
    previous = speed;
  }
  // Section 6.2: about 0.04 m/s at 1.34 V to 0.15 m/s at 3.35 V.
  EXPECT_NEAR(mean_speed(1.34, 0.0, 3.0, 5.0), 0.043, 0.006);
  EXPECT_NEAR(mean_speed(3.35, 0.0, 3.0, 5.0), 0.15, 0.012);
}

TEST(RigDynamics, MechanicalTimeConstantIsAFewTenthsOfASecond) {
  RigParams p;
  MflmRig rig(p, step_voltage(2.68, 1.0, 10.0));
  const double final_speed = mean_speed(2.68, 0.0, 2.5, 3.0);
  double t63 = -1;
  for (Time t = seconds_to_time(1.0); t <= seconds_to_time(3.0); t += 1'000'000) {
    rig.advance_to(t);
    if (rig.sample(t).base_v >= 0.632 * final_speed) {
      t63 = time_to_seconds(t) - 1.0;
      break;
    }
  }
  std::printf("63 %% of steady speed after %.3f s\n", t63);
  EXPECT_GT(t63, 0.1);
  EXPECT_LT(t63, 0.5);
}

TEST(RigDynamics, LowestVoltageCannotMoveTheRobotWith30Grams) {
  for (double payload : {0.0, 0.03}) {
    RigParams p;
    p.payload = payload;
    MflmRig rig(p, step_voltage(0.67, 1.0, 10.0));
    double vmax = 0;
    for (Time t = 0; t <= seconds_to_time(11.0); t += 1'000'000) {
      rig.advance_to(t);
      vmax = std::max(vmax, std::abs(rig.sample(t).base_v));
    }
    const double d = rig.sample(rig.now()).base_d;
    std::printf("0.67 V, payload %.2f kg: travelled %.5f m, max speed %.5f m/s\n", payload, d, vmax);
    if (payload > 0) {
      EXPECT_LT(std::abs(d), 1e-6);
      EXPECT_LT(vmax, 1e-5);
    } else {
      EXPECT_LT(std::abs(d), 0.05);  // briefly or not at all
    }
  }
  // 1.34 V moves it with 30 g (section 6.3.3 tested from 1.34 V).
  EXPECT_GT(mean_speed(1.34, 0.03, 3.0, 5.0), 0.03);
}

TEST(RigDynamics, HaltStopsThePlatformAndTheBeamRingsAfter) {
  RigParams p;
  MflmRig rig(p, step_voltage(2.68, 1.0, 10.0), {{Disturbance::Kind::halt, 6.0, 2.0, 0.0}});
  double before = 0, ring = 0, vmax_halt = 0, v_after = 0;
  for (Time t = 0; t <= seconds_to_time(10.0); t += 500'000) {
    rig.advance_to(t);
    const RigTruth s = rig.sample(t);
    const double ts = time_to_seconds(t);
    if (ts >= 5.0 && ts < 6.0) before = std::max(before, std::abs(s.tip_w));
    if (ts >= 6.0 && ts < 7.0) ring = std::max(ring, std::abs(s.tip_w));
    if (ts >= 6.001 && ts < 8.0) vmax_halt = std::max(vmax_halt, std::abs(s.base_v));
    if (ts >= 9.0) v_after = s.base_v;
  }
  std::printf("amplitude before halt %.4f m, after %.4f m; speed after release %.4f m/s\n", before, ring, v_after);
  EXPECT_EQ(vmax_halt, 0.0);
  EXPECT_GT(ring, 0.004);
  EXPECT_GT(ring, 2.0 * before);
  EXPECT_GT(v_after, 0.05);  // released, it drives on
}

TEST(RigDynamics, PushAndPayloadDisturbances) {
  RigParams p;
  MflmRig pushed(p, step_voltage(0, 0, 0), {{Disturbance::Kind::push, 1.0, 0.02, 0.3}});
  MflmRig loaded(p, step_voltage(0, 0, 0), {{Disturbance::Kind::payload, 0.5, 0.0, 0.04}});
  pushed.advance_to(seconds_to_time(1.05));
  EXPECT_GT(pushed.sample(pushed.now()).base_v, 0.05);
  loaded.advance_to(seconds_to_time(1.0));
  EXPECT_DOUBLE_EQ(loaded.params().payload, 0.04);
  EXPECT_NEAR(loaded.beam().target_omega, 10.98, 1e-9);
}

TEST(RigDynamics, FirstModeMatchesAppendixD12ForEveryPayload) {
  const double expected[] = {16.0719862410150, 14.16, 12.8715, 11.789484150148837, 10.98, 10.26975310155627, 9.6843890106713};
  for (int k = 0; k < 7; ++k) {
    const double payload = 0.01 * k;
    const FreeVibration f = free_vibration(payload, 0.08, 4.0);
    std::printf("payload %.2f kg: first mode %.3f rad/s (D.12 %.3f)\n", payload, f.omega, expected[k]);
    EXPECT_NEAR(f.omega, expected[k], 0.02 * expected[k]) << payload;
  }
}

TEST(RigDynamics, DampingRatioAsMeasured) {
  const FreeVibration f = free_vibration(0.0, 0.02, 8.0);
  ASSERT_GT(f.peaks.size(), 12u);
  const int n = 10;
  const double zeta = std::log(f.peaks[1] / f.peaks[1 + n]) / (2.0 * std::numbers::pi * n);
  std::printf("damping ratio from %d cycles: %.5f\n", n, zeta);
  EXPECT_NEAR(zeta, 0.0135, 0.0015);
}

TEST(RigDynamics, FrequencyRisesAsTheAmplitudeDecays) {
  const double small = free_vibration(0.0, 0.01, 1.2).omega;
  const double large = free_vibration(0.0, 0.08, 1.2).omega;
  std::printf("first mode at 1 cm %.3f rad/s, at 8 cm %.3f rad/s\n", small, large);
  EXPECT_GT(small, large * 1.005);
  EXPECT_LT(small, large * 1.06);
}

TEST(RigDynamics, SecondModeIsPresentAndStiffer) {
  RigParams p;
  MflmRig rig(p, step_voltage(0, 0, 0));
  ASSERT_EQ(rig.beam().n, 2);
  EXPECT_GT(rig.beam().omega[1], 5.0 * rig.beam().omega[0]);
}

}  // namespace

namespace {

// A combination validate() would refuse (a rotor too light for the 100 us step: the gear
// train's fastest rate beyond RK4's reach), integrated anyway through the library: the rig
// says it diverged instead of running on with an unbounded state.
TEST(RigDynamics, ADivergingIntegrationIsAnErrorNotAnEndlessRun) {
  tipcast::rig::RigParams p;
  p.rotor_inertia = 6e-9;
  ASSERT_TRUE(p.validate().has_value()) << "the library refuses this combination when asked";
  tipcast::rig::MflmRig rig(p, tipcast::rig::step_voltage(2.68, 0.0, 10.0));
  try {
    for (tipcast::Time t = 0; t <= tipcast::seconds_to_time(1.0); t += 1'000'000) rig.advance_to(t);
    FAIL() << "a diverged state went unnoticed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("diverged"), std::string::npos) << e.what();
  }
}

}  // namespace
