// The constants of the simulated test rig, with their defaults and where they come from.
//
// The rig is the "world" the estimators and predictors are judged against, so it is
// deliberately richer than the thesis's models (plugins/models): a two-inertia drive with
// gear compliance and backlash, stick-slip rolling resistance scaling with the mass, cable
// drag, and a two-mode nonlinear beam coupled back onto the platform. Every constant is
// a parameter of node `rig.mflm` (and of rig.beam_bench) under the name RigParams::describe
// gives it (src/rig_params.cpp).
//
// Motor constants (Table 4.4) are referred to the gearbox output shaft, as the thesis
// measured them: k_e = 0.482 V s/rad agrees with the 120 rpm free-run speed at 6 V of the
// datasheet (6 / 12.57 rad/s = 0.477), and k_i = 0.1297 N m/A is the measured output
// torque per amp, so k_i / k_e = 0.27 is the gearbox's torque efficiency. L = 1.9 mH and
// R = 4.36 Ohm give the 0.44 ms electrical time constant that sets the integration step.
//
// Inertia (derivation). Table 4.4's J = 0.08083 kg m^2 would give a mechanical time
// constant J R / (k_i k_e) = 5.6 s, far from the sub-second speed-up seen in section 6.2.
// A physically plausible one, referred to the output shaft:
//   rotor      J_r N^2 = 1.0e-6 kg m^2 * 46.85^2          = 2.195e-3 kg m^2
//              (J_r = 10 g cm^2, typical of a 25 mm can motor)
//   robot      m R_w^2 = 1.4218 kg * 0.0325^2 m^2          = 1.502e-3 kg m^2
//              (platform 1.3072 kg + beam 0.1071 kg + tip box 0.0075 kg, D.11 / section 5.4)
//   wheel      J_w     = 1.6e-5 kg m^2 (30 g, 65 mm)
//   total      J       = 3.71e-3 kg m^2
// Damping at the output: electrical k_i k_e / R = 0.01434, gear viscous 0.00102 and
// rolling viscous 0.0022 N m s/rad, total 0.0176: tau_m = J / 0.0176 = 0.21 s (0.26 s
// with the electrical damping alone).
//
// Steady-speed calibration (section 6.2: 0.043 m/s at 1.34 V, 0.15 m/s at 3.35 V). At
// steady speed w (wheel rad/s) the motor gives k_i (V - k_e w) / R; the load is
// T_0 + c w. The two thesis points give c = 0.0038 N m s/rad and T_0 = 0.0159 N m. The
// gear's own Table 4.4 friction (Coulomb 0.00452, viscous 0.00102) takes part of it; the
// rest is rolling resistance of tyre and casters: Coulomb 0.0114 N m = 0.0251 m g R_w
// (a rolling coefficient of 0.025) and viscous 0.0022 N m s/rad (a little below the 0.0028
// the two points leave, because the cable drag takes a few per cent off the speed:
// 0.4 N per metre travelled; 0.15 -> ~0.13 m/s over 10 s at
// 2.68 V, section 6.2 saw a larger drop).
// Breakaway: while the wheel is stuck the motor is stalled, so the gear's (smooth)
// Coulomb friction is zero and the wheel's static friction alone must hold the stall
// torque k_i V / R = 0.01993 N m at 0.67 V. rolling_static = 0.04346 gives 0.0197 N m
// for the bare robot (1.4218 kg): it breaks away when the stall torque has built up and
// then barely creeps (a fraction of a millimetre: once the motor turns, the gear's
// Coulomb friction joins the load) until the cable's drag blocks it (section 6.2.1 saw
// a brief move of a few cm; the rig moves it "briefly or not at all"), and
// 0.02012 N m with 30 g (never moves, section 6.3.3). That 2 % margin holds only because
// the drive's compliance is about critically damped (gear_damping 0.45 N m s/rad with
// 20 N m/rad on the 2.2e-3 kg m^2 motor side: the stall torque rises without overshoot)
// and the gear starts with its teeth in contact (initial_play = 1, as after driving
// forward); a motor spinning up through the play hits the teeth with a torque spike
// several times the stall torque, which breaks any robot away.
//
// Beam (section 5.4, Table 5.1; Appendix D.12). A clamped-free cantilever with a tip
// mass (LED box and accelerometer 7.5 g plus the payload) in `modes` assumed modes (the
// clamped-free shapes), coupled to the platform through the mass matrix. Its stiffness is
// scaled so that the first mode at `calibration_amplitude` has D.12's measured natural
// frequency for beam + payload mass (1/w^2 interpolated linearly in mass, the Rayleigh
// form, extrapolated from the end segments). The stiffness softens with amplitude: the
// elastic potential is V(x) = (1 - d) x / 2 + d x_r / 2 ln(1 + x / x_r), x = q' K q, so the
// restoring force is K q ((1 - d) + d / (1 + x / x_r)), conservative and monotonic, and
// the first-mode frequency falls from w_0 at small amplitude to about w_0 sqrt(1 - d) at
// large (x_r corresponds to a tip amplitude `softening_amplitude`).
//
// Variants (issue 19: a family of rigs the predictors are not tuned on). Two parameters
// exist for them alone, each off by default (0), so the thesis's rig is unchanged:
// - `torque_ripple` a and `torque_ripple_per_rev` n: the motor torque becomes
//   k_i i (1 + a cos(n N th_m)), N th_m the motor shaft's angle (a brushed motor's
//   commutation: n = 6 for a three-slot armature's six commutations per turn). It averages
//   out over a turn; at 0.15 m/s it is a ~200 Hz shake the beam hardly feels but the drive does.
// - `first_mode_frequency` f (Hz): replaces D.12's table. EI is scaled so that mode 1 at
//   `calibration_amplitude`, clamped base, beam + tip box + the starting `payload`, is f;
//   the table is then unused. A payload changed mid-run keeps that EI, so the frequency
//   falls as physics says (with the table the stiffness is re-calibrated to the table's
//   frequency for the new mass: the same D.12 curve). 1.5 Hz to 4 Hz is the family's span.
// The rest of a variant (platform_mass, torque_constant / emf_constant, backlash, the
// rolling_* friction, cable_drag, damping_ratio, payload) are the constants above, and the
// sensors' (camera_lag_mean, camera_fps_min/max, accel_noise_pp, accel_bias_std) theirs.
// validate() refuses what cannot simulate: a step the RK4 integration cannot hold against
// the drive's fastest rates (R / L; the gear train in contact, which a small rotor_inertia
// makes fast: 6e-9 kg m^2 diverged at the 100 us step), a first_mode_frequency below
// 0.2 Hz, breakaway friction below sliding friction, a table that does not pair up.
#pragma once

#include <cstdint>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "tipcast/models/beam.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::rig {

/// The most assumed modes the beam model takes (`modes` 1 to 4).
constexpr int kMaxModes = 4;
/// Lowest first_mode_frequency (Hz) other than 0, the table.
constexpr double kMinFirstModeFrequency = 0.2;
/// Largest step times the drive's fastest rate (R / L, the gear train's contact mode): RK4
/// is stable up to 2.78 on the real axis, 2.83 on the imaginary; a little margin.
constexpr double kMaxStepTimesRate = 2.5;

struct RigParams {
  // Motor (Table 4.4, referred to the gearbox output shaft).
  double inductance = 1.9e-3;         ///< L, H
  double resistance = 4.36;           ///< R, Ohm
  double emf_constant = 0.482;        ///< k_e, V s/rad at the output shaft
  double torque_constant = 0.1297;    ///< k_i, N m/A at the output shaft
  double gear_ratio = 46.85;          ///< N
  double rotor_inertia = 1.0e-6;      ///< J_r, kg m^2 at the motor shaft
  double gear_viscous = 0.00102;      ///< v, N m s/rad at the output (Table 4.4)
  double gear_coulomb = 0.00452;      ///< T_coul, N m at the output (Table 4.4)
  double gear_friction_speed = 0.01;  ///< rad/s: tanh smoothing of the gear's Coulomb friction
  double torque_ripple = 0.0;         ///< relative amplitude of the motor torque's ripple, 0 = none (0 .. 0.5)
  double torque_ripple_per_rev = 6.0; ///< ripple cycles per motor shaft revolution (brushed: commutations per turn)
  // Gear compliance and backlash between motor and wheel.
  double gear_stiffness = 20.0;       ///< N m/rad at the output
  double gear_damping = 0.45;         ///< N m s/rad, in contact only (about critical: tyre rubber, grease)
  double backlash = 0.026;            ///< total play at the output, rad (1.5 degrees)
  double initial_play = 1.0;          ///< where the gear starts in its play: -1 .. 1 (1: teeth in contact, driving forward)
  // Platform.
  double platform_mass = 1.3072;      ///< kg, chassis with motor, batteries, camera (D.11)
  double wheel_radius = 0.0325;       ///< m (65 mm wheel)
  double wheel_inertia = 1.6e-5;      ///< kg m^2
  double gravity = 9.81;              ///< m/s^2
  double rolling_static = 0.04346;     ///< breakaway torque / (m g R_w)
  double rolling_coulomb = 0.0251;    ///< sliding torque / (m g R_w)
  double rolling_viscous = 0.0022;    ///< N m s/rad at the wheel
  double stribeck_speed = 0.01;       ///< m/s: how fast breakaway falls to sliding friction
  double cable_drag = 0.4;            ///< N per metre travelled (umbilical cable), 0 = none
  // Beam (Table 5.1) and tip.
  double youngs_modulus = 190e9;      ///< E, Pa
  double beam_width = 0.0288;         ///< m
  double beam_thickness = 0.00096;    ///< m (vibration across the thickness)
  double beam_length = 0.53;          ///< m
  double beam_density = 7308.864;     ///< kg/m^3 (107.1 g beam)
  double tip_mass = 0.0075;           ///< kg, LED box and accelerometer
  double payload = 0.0;               ///< kg added at the tip
  int modes = 2;                      ///< assumed modes, 1 to 4
  double damping_ratio = 0.0135;      ///< first mode (D.12)
  double damping_ratio_higher = 0.01; ///< second and higher modes
  double softening = 0.07;            ///< d: fraction of stiffness lost at large amplitude
  double softening_amplitude = 0.05;  ///< m, tip amplitude where half of it is lost
  double calibration_amplitude = 0.06;  ///< m, tip amplitude at which the table frequency holds
  double first_mode_frequency = 0.0;  ///< Hz at calibration_amplitude for the starting payload; 0 = D.12's table
  double table_beam_mass = models::kD12BeamMass;  ///< kg, the beam mass D.12 adds the payload to (0.107)
  std::vector<double> table_mass{std::begin(models::kD12TableMass), std::end(models::kD12TableMass)};    ///< kg
  std::vector<double> table_omega{std::begin(models::kD12TableOmega), std::end(models::kD12TableOmega)};  ///< rad/s
  // Integration.
  double step = 100e-6;               ///< s, fixed RK4 step (tau_e / 4.4; a test checks it against 10 us)

  double beam_mass() const { return beam_density * beam_width * beam_thickness * beam_length; }
  double total_mass() const { return platform_mass + beam_mass() + tip_mass + payload; }

  /// Every field but the derived masses: name, unit, range and meaning (src/rig_params.cpp).
  static void describe(FieldList<RigParams>& f);
  /// Across fields: table_mass and table_omega pair up (same length, masses increasing),
  /// breakaway friction is at least the sliding friction (rolling_static >= rolling_coulomb),
  /// first_mode_frequency is 0 or at least kMinFirstModeFrequency, and the step times the
  /// drive's fastest rate (R / L; the gear train in contact, rotor_inertia N^2 against the
  /// wheel and robot) is at most kMaxStepTimesRate: beyond it the integration diverges.
  std::optional<FieldProblem> validate() const;
};

}  // namespace tipcast::rig
