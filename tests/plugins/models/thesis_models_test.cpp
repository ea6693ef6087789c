// Checks the thesis models against the thesis's own numbers and against independent
// integrations (issue 3, "Checks against the thesis").
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tipcast/models/beam.hpp"
#include "tipcast/models/dc_motor.hpp"
#include "tipcast/models/mflm_model.hpp"
#include "tipcast/models/model_preset.hpp"
#include "tipcast/models/vehicle.hpp"

namespace models = tipcast::models;

namespace {

models::MflmParams with_payload(double payload, bool dead_zone = true) {
  models::MflmParams p;
  p.beam.payload = payload;
  p.load.dead_zone = dead_zone;
  return p;
}

/// Velocity after `seconds` of constant voltage from rest, in 1 ms steps.
double velocity_after(models::MflmModel& m, double voltage, double seconds) {
  const int n = static_cast<int>(std::lround(seconds / 1e-3));
  for (int i = 0; i < n; ++i) m.advance(voltage, 1e-3);
  return m.velocity();
}

}  // namespace

TEST(ThesisPlatform, LoadTorqueIsAppendixD11Expression) {
  // D.11, literally: Tm = mu*Rw*(M g x1 - M acc h)/l + 2*(mc*(Rc - Ra)*(M g x2 + M acc h)/(2 l))
  const double M = 1.414333, mu = 0.086, mc = 0.03, x1 = 0.09, x2 = 0.14, l = 0.23, h = 0.045;
  const double Rw = 0.0325, Rc = 0.02, Ra = 0.004, acc = 0.05, g = 9.81;
  const double d11 = mu * Rw * (M * g * x1 - M * acc * h) / l + 2 * (mc * (Rc - Ra) * (M * g * x2 + M * acc * h) / (2 * l));
  const models::VehicleParams v;
  EXPECT_NEAR(models::total_wheel_torque(v, acc), d11, 1e-15);
  const models::MflmModel model;
  EXPECT_NEAR(model.load_torque(), 0.00252 + d11, 1e-15);
  EXPECT_NEAR(model.total_inertia(), 0.08083 + M * Rw * Rw, 1e-15);
}

TEST(ThesisPlatform, SteadyVelocitiesMatchSection62) {
  const models::MflmModel model;
  // Section 6.2 / issue: about 0.080 m/s at 2.01 V and about 0.164 m/s (10 m/min) at 3.35 V.
  EXPECT_NEAR(model.steady_velocity(2.01), 0.080, 0.002);
  EXPECT_NEAR(model.steady_velocity(3.35), 0.164, 0.002);
  // The simulated approach settles on the closed-form steady state (time constant ~5.4 s).
  models::MflmModel sim;
  EXPECT_NEAR(velocity_after(sim, 2.01, 80.0), model.steady_velocity(2.01), 1e-5);
}

TEST(ThesisPlatform, DeadZoneHoldsAtLowVoltageWithPayload) {
  // Section 6.3.3: with a 30 g payload the platform does not move at 0.67 V.
  models::MflmModel held(with_payload(0.03));
  EXPECT_EQ(velocity_after(held, 0.67, 10.0), 0.0);
  EXPECT_EQ(held.state().position, 0.0);
  EXPECT_TRUE(held.at_rest());
  EXPECT_EQ(held.steady_velocity(0.67), 0.0);
  // The bare linear eq. 3.48, as D.11 feeds it, would drive the platform backwards.
  models::MflmModel linear(with_payload(0.03, false));
  EXPECT_LT(velocity_after(linear, 0.67, 10.0), -1e-3);
}

TEST(ThesisPlatform, StopsAndStaysStoppedWhenTheVoltageIsRemoved) {
  models::MflmModel m;
  velocity_after(m, 2.68, 10.0);
  ASSERT_GT(m.velocity(), 0.05);
  velocity_after(m, 0.0, 30.0);
  EXPECT_EQ(m.velocity(), 0.0);
  EXPECT_TRUE(m.at_rest());
  const double parked = m.state().position;
  velocity_after(m, 0.0, 5.0);
  EXPECT_EQ(m.state().position, parked);
}

TEST(ThesisPlatform, TraceWithinHalfPercentOfIndependentIntegration) {
  // The same equations integrated independently: the RK4 DC motor at a 20 us step, with
  // the total inertia, viscous friction, and the load torque as a resisting torque that
  // also holds at rest (breakaway = load).
  const models::MflmModel exact_params;
  models::DcMotorParams rk;
  rk.inertia = exact_params.total_inertia();
  rk.friction = {0.0, 0.0, 0.00102, 0.0, 2.0};
  models::DcMotor reference(rk);
  models::MflmModel exact;
  const double load = exact.load_torque(), rw = 0.0325;
  double max_diff = 0.0, max_v = 0.0;
  for (int k = 0; k < 14000; ++k) {  // step 1 s .. 11 s, then coast to 14 s
    const double t = k * 1e-3;
    const double voltage = (t >= 1.0 && t < 11.0) ? 3.35 : 0.0;
    exact.advance(voltage, 1e-3);
    reference.step(voltage, load, 1e-3);
    max_diff = std::max(max_diff, std::abs(exact.velocity() - reference.state().speed * rw));
    max_v = std::max(max_v, exact.velocity());
  }
  ASSERT_GT(max_v, 0.1);
  EXPECT_LT(max_diff, 0.005 * max_v) << "max |exact - rk4| = " << max_diff;
}

TEST(ThesisPlatform, ExactDiscretisationDoesNotDependOnStepLength) {
  models::MflmModel fine, coarse;
  for (int i = 0; i < 5000; ++i) fine.advance(2.01, 1e-4);  // 0.5 s
  for (int i = 0; i < 10; ++i) coarse.advance(2.01, 0.05);
  EXPECT_NEAR(fine.velocity(), coarse.velocity(), 1e-9 * std::abs(fine.velocity()) + 1e-15);
  EXPECT_NEAR(fine.state().deflection, coarse.state().deflection, 1e-12);
  EXPECT_NEAR(fine.state().position, coarse.state().position, 1e-12);
}

TEST(ThesisPlatform, RejectsImpossibleConstants) {
  models::MflmParams p;
  p.motor.resistance = 0.0;
  EXPECT_THROW(models::MflmModel{p}, std::invalid_argument);
  models::MflmModel m;
  EXPECT_THROW(m.advance(1.0, -1e-3), std::invalid_argument);
  EXPECT_THROW(m.advance(std::nan(""), 1e-3), std::invalid_argument);
}

TEST(ThesisBeam, TableValuesAndDerivedCoefficients) {
  const models::BeamParams b;
  EXPECT_NEAR(b.second_moment(), 2.123e-12, 0.001e-12);  // Table 5.1, from b h^3 / 12
  EXPECT_NEAR(b.mass(), 0.1071, 0.0001);                  // Table 5.1: 107.1 g
  EXPECT_NEAR(models::rayleigh_coefficient(), 3.664, 0.0005);  // eq. 3.98
  EXPECT_NEAR(models::effective_mass_coefficient(), 0.2235, 0.00005);  // eq. 3.100
  EXPECT_NEAR(models::static_tip_deflection(b, 1.0), std::pow(0.53, 3) / (3 * 190e9 * b.second_moment()), 1e-12);
}

TEST(ThesisBeam, CharacteristicRoots) {
  const auto r = models::cantilever_roots(4);
  EXPECT_NEAR(r[0], 1.8751, 1e-4);
  EXPECT_NEAR(r[1], 4.6941, 1e-4);
  EXPECT_NEAR(r[2], 7.8548, 1e-4);
  EXPECT_NEAR(r[3], 10.9955, 1e-4);
  // A tip mass lowers every root.
  const auto loaded = models::cantilever_roots(2, 0.5);
  EXPECT_LT(loaded[0], r[0]);
  EXPECT_LT(loaded[1], r[1]);
}

TEST(ThesisBeam, RayleighIsAnUpperBoundAboutFourPercentAboveTheExactMode) {
  const models::BeamParams b;
  const double ratio = models::rayleigh_frequency_hz(b) / models::exact_first_mode_hz(b);
  EXPECT_NEAR(ratio, 3.664 / (1.8751 * 1.8751), 1e-3);
  EXPECT_GT(ratio, 1.0);
  EXPECT_NEAR(ratio, 1.042, 0.005);
}

TEST(ThesisBeam, NaturalFrequencyWithPayloadEq3102) {
  double previous = 1e9, previous_ratio = 2.0;
  for (int grams = 0; grams <= 60; grams += 10) {
    models::BeamParams b;
    b.payload = grams * 1e-3;
    const double f = models::natural_frequency_hz(b);
    const double expected = std::sqrt(3 * b.flexural_rigidity() / ((0.2235 * b.mass() + b.payload) * std::pow(0.53, 3))) /
                            (2 * std::numbers::pi);
    EXPECT_NEAR(f, expected, 2e-4 * expected) << grams << " g";
    EXPECT_LT(f, previous);
    previous = f;
    // Against the exact Euler-Bernoulli mode with a tip mass: at 0 g eq. 3.102 is the
    // Rayleigh estimate (4.2 % high); a heavier tip dominates the inertia and the lumped
    // estimate closes in, from above.
    const double ratio = f / models::exact_first_mode_hz(b);
    EXPECT_GT(ratio, 1.0) << grams << " g";
    EXPECT_LT(ratio, 1.043) << grams << " g";
    if (grams > 0) {
      EXPECT_LT(ratio, previous_ratio) << grams << " g";
    }
    previous_ratio = ratio;
    EXPECT_NEAR(models::payload_from_frequency(b, f), b.payload, 1e-12);
  }
  const models::BeamParams bare;
  EXPECT_NEAR(models::natural_frequency_hz(bare), 2.93, 0.01);
}

TEST(ThesisBeam, ModeShapesMeetBoundaryConditionsAndAreOrthogonal) {
  const double L = 0.53;
  std::vector<models::ModeShape> modes;
  for (int i = 1; i <= 3; ++i) modes.emplace_back(i, L);
  for (const auto& m : modes) {
    const double scale = std::abs(m.value(L));
    ASSERT_GT(scale, 0.1);
    EXPECT_NEAR(m.value(0.0), 0.0, 1e-12);
    EXPECT_NEAR(m.d1(0.0), 0.0, 1e-9);
    EXPECT_NEAR(m.d2(L) / (m.beta() * m.beta()), 0.0, 1e-6 * scale);
    EXPECT_NEAR(m.d3(L) / std::pow(m.beta(), 3), 0.0, 1e-6 * scale);
  }
  // Simpson's rule on 2000 intervals.
  auto inner = [&](const models::ModeShape& a, const models::ModeShape& b) {
    const int n = 2000;
    double s = 0.0;
    for (int k = 0; k <= n; ++k) {
      const double x = L * k / n, w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      s += w * a.value(x) * b.value(x);
    }
    return s * L / (3.0 * n);
  };
  for (int i = 0; i < 3; ++i) {
    for (int j = i + 1; j < 3; ++j) {
      EXPECT_NEAR(inner(modes[i], modes[j]) / std::sqrt(inner(modes[i], modes[i]) * inner(modes[j], modes[j])), 0.0, 1e-6);
    }
  }
}

TEST(ThesisBeam, FreeResponseMatchesInitialConditionsAndTheBeamEquation) {
  const models::BeamParams b;
  const models::BeamEquation e = models::beam_equation(b);
  const double wn = std::sqrt(e.stiffness / e.modal_mass), zeta = e.damping / (2 * std::sqrt(e.stiffness * e.modal_mass));
  for (const auto& [w0, v0] : {std::pair{0.08, 0.0}, {0.0, 0.3}, {-0.02, 0.1}, {0.05, -0.4}}) {
    const models::FreeResponse r(wn, zeta, w0, v0);
    EXPECT_NEAR(r.value(0.0), w0, 1e-12);
    EXPECT_NEAR(r.rate(0.0), v0, 1e-12);
    models::BeamDynamics beam(b);
    beam.reset(w0, v0);
    for (int k = 1; k <= 3000; ++k) {
      beam.advance(0.0, 1e-3);
      if (k % 500 == 0) {
        EXPECT_NEAR(beam.deflection(), r.value(k * 1e-3), 1e-9);
        EXPECT_NEAR(beam.rate(), r.rate(k * 1e-3), 1e-8);
      }
    }
  }
  // Amplitude decays by exp(-zeta wn t) per eq. 3.75.
  const models::FreeResponse r(wn, zeta, 0.08, 0.0);
  const double period = 2 * std::numbers::pi / r.damped_frequency();
  EXPECT_NEAR(r.value(10 * period) / r.value(0.0), std::exp(-zeta * wn * 10 * period), 1e-9);
}

TEST(ThesisBeam, ConstantBaseAccelerationSettlesAtStaticDeflection) {
  const models::BeamParams b;
  models::BeamDynamics beam(b);
  for (int k = 0; k < 60000; ++k) beam.advance(0.5, 1e-3);  // 60 s, zeta ~0.027
  const models::BeamEquation e = models::beam_equation(b);
  EXPECT_NEAR(beam.deflection(), e.forcing_mass * 0.5 / e.stiffness, 1e-6);
}

TEST(ThesisBeam, DampingRatioEq380) {
  const models::BeamParams b;
  EXPECT_NEAR(models::damping_ratio(b), 0.024 / (2 * std::sqrt(b.stiffness() * 0.2235 * b.mass())), 1e-4);
}

TEST(ThesisMotor, RigidMotorReachesTransferFunctionSteadyState) {
  // Eq. 3.47 at s = 0 with Coulomb friction: w = (k_i V - R T_c) / (R v + k_i k_e).
  models::DcMotorParams p;
  p.inertia = 0.001;  // fast, so the test is short
  models::DcMotor m(p);
  for (int k = 0; k < 2000; ++k) m.step(6.0, 0.0, 1e-3);
  EXPECT_NEAR(m.state().speed, m.steady_speed(6.0, 0.0), 1e-6);
  EXPECT_NEAR(m.steady_speed(6.0, 0.0), (0.1297 * 6 - 4.36 * 0.00452) / (4.36 * 0.00102 + 0.1297 * 0.482), 1e-12);
}

TEST(ThesisMotor, StaticFrictionHoldsBelowBreakaway) {
  models::DcMotorParams p;
  p.inertia = 0.001;
  models::DcMotor m(p);
  // Stall torque k_i V / R just below the 0.00782 N m breakaway torque: no creeping.
  const double v = 0.95 * 0.00782 * 4.36 / 0.1297;
  for (int k = 0; k < 1000; ++k) m.step(v, 0.0, 1e-3);
  EXPECT_EQ(m.state().speed, 0.0);
  EXPECT_EQ(m.state().angle, 0.0);
  models::DcMotor n(p);
  for (int k = 0; k < 1000; ++k) n.step(1.1 * 0.00782 * 4.36 / 0.1297, 0.0, 1e-3);
  EXPECT_GT(n.state().speed, 0.0);
}

TEST(ThesisMotor, StribeckDropsFrictionWithSpeed) {
  models::FrictionParams fp;
  fp.stribeck_velocity = 0.5;
  const models::Friction f(fp);
  EXPECT_NEAR(f.kinetic(1e-6), 0.00782, 1e-6);  // static level at creep speed
  EXPECT_NEAR(f.kinetic(5.0), 0.00452 + 0.00102 * 5.0, 1e-9);
  EXPECT_LT(f.kinetic(0.6) - 0.00102 * 0.6, f.kinetic(0.1) - 0.00102 * 0.1);
  EXPECT_NEAR(f.kinetic(-5.0), -f.kinetic(5.0), 1e-15);
  EXPECT_TRUE(f.sticks(0.0078));
  EXPECT_FALSE(f.sticks(-0.0079));
}

TEST(ThesisMotor, TwoMassCouplingTransmitsSpeedThroughTheGear) {
  models::DcMotorParams p;
  p.inertia = 1e-4;
  p.friction = {0.0, 0.0, 1e-4, 0.0, 2.0};
  p.gear = models::GearCoupling{};
  p.max_step = 5e-6;
  models::DcMotor m(p);
  for (int k = 0; k < 3000; ++k) m.step(6.0, 0.0, 1e-3);
  ASSERT_GT(m.state().speed, 1.0);
  EXPECT_NEAR(m.state().wheel_speed * p.gear->ratio, m.state().speed, 1e-3 * m.state().speed);
}

TEST(ThesisPresets, ThesisPresetFileEqualsTheBuiltInValues) {
  const auto preset = models::load_preset_file(models::resolve_preset("thesis", ""));
  const models::MflmParams defaults;
  std::size_t constants = 0;
  for (const auto& f : tipcast::fields_of<models::MflmParams>().fields()) {
    if (f.spec.type != tipcast::ParamType::number) continue;  // dead_zone is an option, not a constant
    ++constants;
    ASSERT_TRUE(preset.gives(f.spec.name)) << f.spec.name << " missing from thesis.yaml";
    EXPECT_EQ(f.get(preset.values), f.get(defaults)) << f.spec.name;
  }
  EXPECT_EQ(preset.given.size(), constants);
  EXPECT_EQ(constants, 26u);
}

TEST(ThesisVehicle, WheelLoadsBalanceForcesAndMoments) {
  const models::VehicleParams v;
  for (double a : {0.0, 0.05, 0.5, -0.3}) {
    const auto n = models::wheel_loads(v, a);
    EXPECT_NEAR(n.front + n.rear, v.mass * v.gravity, 1e-12);  // eq. 3.24
    // eq. 3.26 about the centre of gravity, with F_t + F_w = m a (eq. 3.25) and l = x1 + x2.
    EXPECT_NEAR(n.rear * v.x_rear - n.front * v.x_front - v.mass * a * v.cg_height, 0.0, 1e-12);
    EXPECT_NEAR(n.rear_each * 2.0, n.rear, 1e-15);  // eq. 3.31
  }
  // Accelerating shifts load to the rear (the front wheel lifts).
  EXPECT_LT(models::wheel_loads(v, 1.0).front, models::wheel_loads(v, 0.0).front);
  EXPECT_NEAR(models::virtual_radius(v), 0.016, 1e-15);  // eq. 3.34
  EXPECT_NEAR(models::acceleration_torque(v, 0.2), 0.2 * v.mass * v.wheel_radius, 1e-15);  // eq. 3.40
  EXPECT_NEAR(models::platform_velocity(v, 2.0), 0.065, 1e-15);  // eq. 3.50
  // eq. 3.41: J dw/dt + T_fr + (tau_t + tau_acc) / eta.
  EXPECT_NEAR(models::motor_torque(v, 0.2, 0.01, 3.0, 0.005, 46.85),
              0.01 * 3.0 + 0.005 + (models::total_wheel_torque(v, 0.2) + models::acceleration_torque(v, 0.2)) / 46.85, 1e-15);
}
