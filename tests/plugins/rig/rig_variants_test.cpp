// The rig's variant parameters (issue 19, part 1: a family of rigs the predictors are not
// tuned on): torque ripple and a set first-mode frequency do what they say, every corner of
// the family simulates sanely (signs of docs/conventions.md, nothing NaN, bounded), nonsense
// combinations are refused naming the field, and every parameter the family varies is
// settable from a pipeline.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "tipcast/rig/mflm_rig.hpp"

namespace {

using tipcast::check_fields;
using tipcast::seconds_to_time;
using tipcast::Time;
using tipcast::time_to_seconds;
using namespace tipcast::rig;

/// First-mode frequency (Hz) from the zero crossings of the truth's tip deflection over
/// [t0, t1] of a beam released from w0 with its base held (rig.mflm's initial_tip_deflection
/// with hold_base: true).
double free_vibration_hz(MflmRig& rig, double t0, double t1) {
  std::vector<double> crossings;
  double prev = 0, prev_t = 0;
  bool first = true;
  for (Time t = seconds_to_time(t0); t <= seconds_to_time(t1); t += 100'000) {
    rig.advance_to(t);
    const double w = rig.sample(t).tip_w, ts = time_to_seconds(t);
    if (!first && (prev > 0) != (w > 0)) crossings.push_back(prev_t + (ts - prev_t) * prev / (prev - w));
    prev = w;
    prev_t = ts;
    first = false;
  }
  if (crossings.size() < 3) return 0.0;
  return 0.5 * static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
}

TEST(RigVariants, FirstModeFrequencyIsTheFreeVibrationAtTheCalibrationAmplitude) {
  for (const double f : {1.5, 2.5, 4.0}) {
    for (const double payload : {0.0, 0.1}) {
      RigParams p;
      p.first_mode_frequency = f;
      p.payload = payload;
      MflmRig rig(p, step_voltage(0, 0, 0));
      rig.hold_base(true);
      rig.set_tip_deflection(p.calibration_amplitude);
      const double measured = free_vibration_hz(rig, 0.0, 2.5);  // the first few cycles, near the 6 cm it starts from
      std::printf("first_mode_frequency %.1f Hz, payload %.2f kg: free vibration %.3f Hz\n", f, payload, measured);
      EXPECT_NEAR(measured, f, 0.03 * f) << f << " Hz, payload " << payload;
    }
  }
}

TEST(RigVariants, APayloadAddedMidRunLowersASetFrequencyAsPhysicsSays) {
  RigParams p;
  p.first_mode_frequency = 2.5;
  MflmRig rig(p, step_voltage(0, 0, 0), {{Disturbance::Kind::payload, 0.5, 0.0, 0.05}});
  const double scale = rig.beam().stiffness_scale;
  rig.hold_base(true);
  rig.advance_to(seconds_to_time(1.0));
  EXPECT_DOUBLE_EQ(rig.params().payload, 0.05);
  EXPECT_DOUBLE_EQ(rig.beam().stiffness_scale, scale) << "the beam keeps its EI";
  // The same beam built with 50 g from the start: its free vibration, scaled by the EI kept.
  RigParams loaded = p;
  loaded.payload = 0.05;
  loaded.first_mode_frequency = 0.0;
  loaded.table_mass.clear();
  loaded.table_omega.clear();
  const BeamModel bare = build_beam(loaded), kept = build_beam(loaded, scale);
  EXPECT_NEAR(kept.omega[0], bare.omega[0] * std::sqrt(scale), 1e-9 * kept.omega[0]);
  const double r = std::sqrt(softening_frequency_ratio2(p.softening, p.softening_amplitude, p.calibration_amplitude));
  const double expected_hz = kept.omega[0] * r / (2.0 * std::numbers::pi);
  EXPECT_LT(expected_hz, 2.5 * 0.85) << "50 g on a 7.5 g tip box and a 107 g beam lowers it by more than 15 %";
  // Measured on the running rig after the change.
  rig.set_tip_deflection(p.calibration_amplitude);
  const double measured = free_vibration_hz(rig, 1.0, 3.5);
  std::printf("2.5 Hz beam with 50 g added mid-run: %.3f Hz (expected %.3f Hz)\n", measured, expected_hz);
  EXPECT_NEAR(measured, expected_hz, 0.03 * expected_hz);
  // With the table instead, the new payload takes D.12's frequency for it (as before issue 19).
  MflmRig table(RigParams{}, step_voltage(0, 0, 0), {{Disturbance::Kind::payload, 0.5, 0.0, 0.04}});
  table.advance_to(seconds_to_time(1.0));
  EXPECT_NEAR(table.beam().target_omega, 10.98, 1e-9);
}

/// Amplitude of x's component at the ripple's phase n N th_m over a steady run: the
/// projection of x on cos and sin of that phase.
struct RippleProbe {
  double mean_speed = 0.0;
  double accel_at_ripple = 0.0;  ///< m/s^2, base_a's amplitude at the ripple frequency
};

RippleProbe probe_ripple(double ripple) {
  RigParams p;
  p.torque_ripple = ripple;
  MflmRig rig(p, step_voltage(2.68, 0.5, -1));
  double c = 0, s = 0, v = 0;
  int n = 0;
  for (Time t = seconds_to_time(3.0); t <= seconds_to_time(5.0); t += 20'000) {  // 50 kHz
    rig.advance_to(t);
    const RigTruth x = rig.sample(t);
    const double phase = p.torque_ripple_per_rev * p.gear_ratio * x.motor_angle;
    c += x.base_a * std::cos(phase);
    s += x.base_a * std::sin(phase);
    v += x.base_v;
    ++n;
  }
  return {v / n, 2.0 * std::hypot(c, s) / n};
}

TEST(RigVariants, TorqueRippleShakesThePlatformAtItsOrderOfTheMotorAngle) {
  const RippleProbe smooth = probe_ripple(0.0), rippled = probe_ripple(0.1);
  std::printf("base_a at 6 per motor rev: %.4f m/s^2 smooth, %.4f m/s^2 with 10 %% ripple; speed %.4f / %.4f m/s\n",
              smooth.accel_at_ripple, rippled.accel_at_ripple, smooth.mean_speed, rippled.mean_speed);
  EXPECT_GT(rippled.accel_at_ripple, 10.0 * smooth.accel_at_ripple);
  EXPECT_GT(rippled.accel_at_ripple, 0.01);
  EXPECT_NEAR(rippled.mean_speed, smooth.mean_speed, 0.02 * smooth.mean_speed) << "it averages out over a turn";
}

/// One corner of the family.
struct Corner {
  std::string name;
  std::function<void(RigParams&)> apply;
};

std::vector<Corner> corners() {
  auto motor = [](double k) {
    return [k](RigParams& p) {
      p.torque_constant *= k;
      p.emf_constant *= k;
    };
  };
  auto rolling = [](double k) {
    return [k](RigParams& p) {
      p.rolling_static *= k;
      p.rolling_coulomb *= k;
      p.rolling_viscous *= k;
    };
  };
  return {
      {"nominal", [](RigParams&) {}},
      {"platform_mass -30%", [](RigParams& p) { p.platform_mass *= 0.7; }},
      {"platform_mass +30%", [](RigParams& p) { p.platform_mass *= 1.3; }},
      {"motor constants -15%", motor(0.85)},
      {"motor constants +15%", motor(1.15)},
      {"backlash 0", [](RigParams& p) { p.backlash = 0.0; }},
      {"backlash 0.052", [](RigParams& p) { p.backlash = 0.052; }},
      {"rolling friction -50%", rolling(0.5)},
      {"rolling friction +50%", rolling(1.5)},
      {"cable_drag 0", [](RigParams& p) { p.cable_drag = 0.0; }},
      {"cable_drag 0.8", [](RigParams& p) { p.cable_drag = 0.8; }},
      {"torque_ripple 0.1", [](RigParams& p) { p.torque_ripple = 0.1; }},
      {"first mode 1.5 Hz", [](RigParams& p) { p.first_mode_frequency = 1.5; }},
      {"first mode 4 Hz", [](RigParams& p) { p.first_mode_frequency = 4.0; }},
      {"damping 0.005", [](RigParams& p) { p.damping_ratio = 0.005; }},
      {"damping 0.05", [](RigParams& p) { p.damping_ratio = 0.05; }},
      {"payload 0.1 kg", [](RigParams& p) { p.payload = 0.1; }},
      {"all heavy, weak, sticky, soft", [](RigParams& p) {
         p.platform_mass *= 1.3;
         p.torque_constant *= 0.85;
         p.emf_constant *= 0.85;
         p.backlash = 0.052;
         p.rolling_static *= 1.5;
         p.rolling_coulomb *= 1.5;
         p.rolling_viscous *= 1.5;
         p.cable_drag = 0.8;
         p.torque_ripple = 0.1;
         p.first_mode_frequency = 1.5;
         p.damping_ratio = 0.005;
         p.payload = 0.1;
       }},
      {"all light, strong, slippery, stiff", [](RigParams& p) {
         p.platform_mass *= 0.7;
         p.torque_constant *= 1.15;
         p.emf_constant *= 1.15;
         p.backlash = 0.0;
         p.rolling_static *= 0.5;
         p.rolling_coulomb *= 0.5;
         p.rolling_viscous *= 0.5;
         p.cable_drag = 0.0;
         p.first_mode_frequency = 4.0;
         p.damping_ratio = 0.05;
       }},
  };
}

/// What a run shows, sampled at 1 kHz.
struct RunTrace {
  bool finite = true;
  double max_abs_w = 0.0;
  double first_w = 0.0;  ///< the tip's first excursion beyond 0.5 mm after the start, m (sign: lag positive)
  double first_a = 0.0;  ///< the platform's acceleration then, m/s^2
  std::vector<double> t, w, v, d;
  double mean_v(double t0, double t1) const {
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] >= t0 && t[i] < t1) {
        sum += v[i];
        ++n;
      }
    }
    return n ? sum / n : 0.0;
  }
};

RunTrace simulate(const RigParams& p, VoltageFunction voltage, double span) {
  MflmRig rig(p, std::move(voltage));
  RunTrace out;
  for (Time t = 0; t <= seconds_to_time(span); t += 1'000'000) {
    rig.advance_to(t);
    const RigTruth s = rig.sample(t);
    for (double x : {s.tip_w, s.tip_w_dot, s.tip_w_ddot, s.base_d, s.base_v, s.base_a, s.current})
      out.finite = out.finite && std::isfinite(x);
    out.max_abs_w = std::max(out.max_abs_w, std::abs(s.tip_w));
    if (out.first_w == 0.0 && std::abs(s.tip_w) > 5e-4) {
      out.first_w = s.tip_w;
      out.first_a = s.base_a;
    }
    out.t.push_back(time_to_seconds(t));
    out.w.push_back(s.tip_w);
    out.v.push_back(s.base_v);
    out.d.push_back(s.base_d);
  }
  return out;
}

TEST(RigVariants, EveryCornerOfTheFamilyDrivesBothWaysWithTheConventionsSigns) {
  for (const Corner& c : corners()) {
    RigParams p;
    c.apply(p);
    ASSERT_EQ(check_fields(p), std::nullopt) << c.name;
    // 2.68 V forward from 0.5 s to 4.5 s, then -2.68 V (driving backwards) from 6 s to 10 s; rest to 12 s.
    const RunTrace r = simulate(p, profile_voltage({{0.5, 2.68}, {4.5, 0.0}, {6.0, -2.68}, {10.0, 0.0}}, false), 12.0);
    const double forward = r.mean_v(3.0, 4.5), backward = r.mean_v(8.5, 10.0);
    const double d_fwd = r.d[4500], d_end = r.d.back();
    std::printf("%-36s forward %.4f m/s, backwards %.4f m/s, first w %+.4f m at a %+.3f m/s^2, max |w| %.4f m\n",
                c.name.c_str(), forward, backward, r.first_w, r.first_a, r.max_abs_w);
    EXPECT_TRUE(r.finite) << c.name;
    // Forward, at roughly the thesis's speed (0.13 m/s nominal): a positive voltage drives it forward.
    EXPECT_GT(forward, 0.05) << c.name;
    EXPECT_LT(forward, 0.3) << c.name;
    EXPECT_GT(d_fwd, 0.2) << c.name;
    // The same voltage negative: backwards at about the same speed (the rig is symmetric).
    EXPECT_LT(backward, 0.0) << c.name;
    EXPECT_NEAR(-backward, forward, 0.1 * forward) << c.name;
    EXPECT_LT(d_end, d_fwd - 0.2) << c.name;
    // The tip lags first: w > 0 while the platform accelerates forward (w'' = a - ... drives it).
    EXPECT_GT(r.first_w, 0.0) << c.name;
    EXPECT_GT(r.first_a, 0.0) << c.name;
    // Bounded: a few centimetres on a 53 cm beam, and at rest at the end.
    EXPECT_LT(r.max_abs_w, 0.1) << c.name;
    EXPECT_EQ(r.v.back(), 0.0) << c.name << ": stuck by its friction when the voltage is off";
  }
}

TEST(RigVariants, ANegativeStepFromRestDrivesBackwardsAndTheTipLeadsFirst) {
  for (const Corner& c : corners()) {
    RigParams p;
    c.apply(p);
    const RunTrace r = simulate(p, step_voltage(-2.68, 0.5, -1), 4.0);
    EXPECT_TRUE(r.finite) << c.name;
    EXPECT_LT(r.mean_v(3.0, 4.0), -0.05) << c.name;
    EXPECT_LT(r.first_a, 0.0) << c.name;
    EXPECT_LT(r.first_w, 0.0) << c.name << ": accelerating backwards, the tip is ahead of the base (w < 0)";
    EXPECT_LT(r.max_abs_w, 0.1) << c.name;
  }
}

TEST(RigVariants, SpeedRisesAboutLinearlyUpAVoltageStaircase) {
  // 1.34, 2.68, 4.02 V for 3 s each (the sections 6.2 voltages and one above).
  const std::vector<std::pair<double, double>> stairs = {{0.5, 1.34}, {3.5, 2.68}, {6.5, 4.02}, {9.5, 0.0}};
  for (const Corner& c : corners()) {
    RigParams p;
    c.apply(p);
    const RunTrace r = simulate(p, profile_voltage(stairs, false), 11.0);
    const double v1 = r.mean_v(2.5, 3.5), v2 = r.mean_v(5.5, 6.5), v3 = r.mean_v(8.5, 9.5);
    std::printf("%-36s %.4f, %.4f, %.4f m/s\n", c.name.c_str(), v1, v2, v3);
    EXPECT_TRUE(r.finite) << c.name;
    EXPECT_GE(v1, 0.0) << c.name << ": never backwards on a positive voltage";
    EXPECT_GT(v2, v1 + 0.03) << c.name;
    EXPECT_GT(v3, v2 + 0.03) << c.name;
    // Affine in the voltage above the dead zone: equal voltage steps, about equal speed
    // steps. A corner whose stiction holds it at 1.34 V (heavy, weak and sticky at once:
    // the dead zone of section 6.3.3 widened) stays still there, and is not judged on it.
    if (v1 > 0.0) {
      EXPECT_NEAR(v3 - v2, v2 - v1, 0.3 * (v3 - v2)) << c.name;
    } else {
      EXPECT_EQ(r.mean_v(0.0, 3.5), 0.0) << c.name << ": stuck, not creeping";
    }
    EXPECT_LT(r.max_abs_w, 0.1) << c.name;
  }
}

TEST(RigVariants, NonsenseCombinationsAreRefusedNamingTheField) {
  RigParams p;
  p.first_mode_frequency = 0.1;
  auto problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "first_mode_frequency");
  EXPECT_NE(problem->message.find("0.2 Hz"), std::string::npos) << problem->message;
  p.first_mode_frequency = 25.0;
  problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "first_mode_frequency");
  p = RigParams{};
  p.torque_ripple = 0.6;
  problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "torque_ripple");
  p = RigParams{};
  p.inductance = 1e-5;  // L / R = 2.3 us against a 100 us step: RK4 on the current diverges
  problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "step");
  EXPECT_NE(problem->message.find("L / R"), std::string::npos) << problem->message;
  p.step = 2e-6;
  EXPECT_EQ(check_fields(p), std::nullopt) << "a step short enough for it is fine";
  // A light rotor makes the gear train's contact mode fast: 6e-9 kg m^2 (h |lambda| = 3.4)
  // diverged at the 100 us step (and the run never ended); 1e-8 (2.1) integrates.
  p = RigParams{};
  p.rotor_inertia = 6e-9;
  problem = check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "step");
  EXPECT_NE(problem->message.find("gear train"), std::string::npos) << problem->message;
  p.rotor_inertia = 1e-8;
  EXPECT_EQ(check_fields(p), std::nullopt);
  const RunTrace r = simulate(p, step_voltage(2.68, 0.5, -1), 3.0);
  EXPECT_TRUE(r.finite);
  EXPECT_NEAR(r.mean_v(2.0, 3.0), simulate(RigParams{}, step_voltage(2.68, 0.5, -1), 3.0).mean_v(2.0, 3.0), 0.005);
}

TEST(RigVariants, TheFamilysParametersAreSettableFromAPipeline) {
  tipcast_test::TempDir tmp;
  const auto r = tipcast_test::run_tipcast(
      {"run", (tipcast_test::source_dir() / "pipelines/rig_only.yaml").string(), "--quiet", "--no-server", "--duration", "3",
       "--record", (tmp / "rec").string(), "--set", "rig.platform_mass=1.7", "--set", "rig.torque_constant=0.11",
       "--set", "rig.emf_constant=0.41", "--set", "rig.backlash=0.052", "--set", "rig.rolling_static=0.065", "--set",
       "rig.rolling_coulomb=0.0377", "--set", "rig.rolling_viscous=0.0033", "--set", "rig.cable_drag=0.8", "--set",
       "rig.torque_ripple=0.1", "--set", "rig.torque_ripple_per_rev=6", "--set", "rig.first_mode_frequency=1.5", "--set",
       "rig.damping_ratio=0.005", "--set", "args.payload=0.1", "--set", "rig.camera_lag_mean=0.15", "--set",
       "rig.camera_fps_min=30", "--set", "rig.camera_fps_max=30", "--set", "rig.accel_noise_pp=[6.72, 6.72, 6.72]",
       "--set", "rig.accel_bias_std=0.1", "--set", "rig.accel_bias_tau=0.8", "--set",
       "rig.voltage_profile=[0.5, -2.68, 1.5, 1.34, 2.0, 2.68]", "--set",
       "rig.disturbances=[{kind: push, t: 2.2, impulse: 0.1}, {kind: payload, t: 2.5, payload: 0.05}]"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto camera = tipcast_test::read_frame_index(tmp / "rec" / "rig.camera.csv");
  ASSERT_GT(camera.size(), 60u);
  EXPECT_LT(camera.size(), 100u) << "30 fps over 3 s";
  double lag = 0;
  for (const auto& f : camera) lag += f.t_avail - f.t;
  EXPECT_NEAR(lag / camera.size(), 0.15, 0.01) << "camera_lag_mean";
  const auto truth = tipcast_test::read_numeric_csv(tmp / "rec" / "rig.truth.csv");
  ASSERT_FALSE(truth.empty());
  EXPECT_LT(truth[2000][4], -0.01) << "backwards on -2.68 V until 1.5 s";
}

}  // namespace
