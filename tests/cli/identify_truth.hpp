// What `tipcast identify rig` should find on a simulated rig, shared by identify_rig_test.cpp
// and identify_loop_test.cpp: the constants computed from rig.mflm's own models at the run's
// amplitude, and the tolerances both hold the fit to (identify_rig_test.cpp says why each).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tipcast/rig/beam_modes.hpp"
#include "tipcast/rig/rig_params.hpp"

namespace identify_test {

/// The beam's first mode and the first-order platform of a rig.
struct RigTruth {
  double omega, zeta, gain, motor_gain, time_constant, dead_band;
};

inline RigTruth rig_truth(const tipcast::rig::RigParams& p, double amplitude) {
  RigTruth t{};
  // Beam: mode 1 of the rig's own modal model at the run's amplitude; its forcing gain is the
  // tip participation (tip . phi1)(phi1 . P) of the mass-normalised mode (M q'' + K q = -P a).
  const tipcast::rig::BeamModel beam = tipcast::rig::build_beam(p);
  t.omega = beam.omega[0] * std::sqrt(tipcast::rig::softening_frequency_ratio2(p.softening, p.softening_amplitude, amplitude));
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> modes(beam.stiffness, beam.mass);
  const Eigen::VectorXd phi1 = modes.eigenvectors().col(0);  // mass-normalised
  t.gain = std::abs(beam.tip.dot(phi1) * phi1.dot(beam.coupling));
  t.zeta = p.damping_ratio;
  // Platform, steady and first order: K = r k_i / (k_i k_e + R c), tau = J R / (k_i k_e + R c),
  // dead band = the sliding friction torque's voltage at stall (rolling + gear Coulomb) R / k_i.
  const double r = p.wheel_radius, c = p.gear_viscous + p.rolling_viscous;
  const double denominator = p.torque_constant * p.emf_constant + p.resistance * c;
  const double inertia = p.rotor_inertia * p.gear_ratio * p.gear_ratio + p.wheel_inertia + p.total_mass() * r * r;
  t.motor_gain = r * p.torque_constant / denominator;
  t.time_constant = inertia * p.resistance / denominator;
  t.dead_band = (p.rolling_coulomb * p.total_mass() * p.gravity * r + p.gear_coulomb) * p.resistance / p.torque_constant;
  return t;
}

/// The run's amplitude: sqrt(2) x the RMS of the true deflection in REC/rig.truth.csv.
inline double recorded_amplitude(const std::filesystem::path& rec) {
  double ss = 0;
  const auto rows = tipcast_test::read_numeric_csv(rec / "rig.truth.csv");
  for (const auto& row : rows) ss += row[1] * row[1];
  return std::sqrt(2.0 * ss / static_cast<double>(rows.size()));
}

/// Name, true value, absolute tolerance.
using Check = std::tuple<std::string, double, double>;

/// The checks of every identification: the beam, the platform both ways and the camera delay.
inline std::vector<Check> identify_checks(const RigTruth& t, double camera_delay) {
  return {{"frequency", t.omega, 0.03 * t.omega},
          {"damping", t.zeta, 0.30 * t.zeta},
          {"forcing_gain", t.gain, 0.05 * t.gain},
          {"motor_gain", t.motor_gain, 0.10 * t.motor_gain},
          {"motor_gain_reverse", t.motor_gain, 0.10 * t.motor_gain},
          {"time_constant", t.time_constant, 0.20 * t.time_constant},
          {"time_constant_reverse", t.time_constant, 0.20 * t.time_constant},
          {"dead_band", t.dead_band, 0.15},
          {"dead_band_reverse", t.dead_band, 0.15},
          {"camera_delay", camera_delay, 0.005}};
}

/// The identified value of `name` in identify rig's --json output (NaN, and a failure, when
/// it is missing or not a number).
inline double value_of(const nlohmann::json& j, const std::string& name) {
  for (const auto& c : j["constants"]) {
    if (c["name"] == name) {
      EXPECT_TRUE(c["value"].is_number()) << name << ": " << c.dump();
      return c["value"].is_number() ? c["value"].get<double>() : std::nan("");
    }
  }
  ADD_FAILURE() << "no constant " << name;
  return std::nan("");
}

/// Each check within its tolerance, printed as the variant's recovered-vs-true table.
inline void expect_recovered(const std::string& variant, const nlohmann::json& j, const std::vector<Check>& checks) {
  std::printf("variant %s\n%-22s %-12s %-12s %s\n", variant.c_str(), "constant", "true", "identified", "tolerance");
  for (const auto& [name, truth, tolerance] : checks) {
    const double got = value_of(j, name);
    std::printf("%-22s %-12.5g %-12.5g %.3g\n", name.c_str(), truth, got, tolerance);
    EXPECT_NEAR(got, truth, tolerance) << name;
  }
}

}  // namespace identify_test
