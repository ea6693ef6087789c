#include "tipcast/rig/rig_params.hpp"

#include <cmath>
#include <sstream>

#include "tipcast/models/constant_bounds.hpp"

namespace tipcast::rig {

namespace {

std::string format_number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

// The quantities the thesis models describe too (the motor's k_e, k_i, R, L and viscous
// friction, all at the gear output as here; gravity, the wheel radius, the beam, the
// payload) take their bounds from models/constant_bounds.hpp, so both accept the same
// values; the rig's own quantities keep theirs.
void RigParams::describe(FieldList<RigParams>& f) {
  namespace bounds = models::bounds;
  f.field(&RigParams::inductance, "inductance", "armature inductance L (Table 4.4)")
      .unit("H")
      .range(bounds::kInductance.min, bounds::kInductance.max);
  f.field(&RigParams::resistance, "resistance", "armature resistance R (Table 4.4)")
      .unit("Ohm")
      .range(bounds::kResistance.min, bounds::kResistance.max);
  f.field(&RigParams::emf_constant, "emf_constant", "back EMF constant k_e at the gear output (Table 4.4)")
      .unit("V s/rad")
      .range(bounds::kEmfConstant.min, bounds::kEmfConstant.max);
  f.field(&RigParams::torque_constant, "torque_constant",
          "torque constant k_i at the gear output, gear efficiency included (Table 4.4)")
      .unit("N m/A")
      .range(bounds::kTorqueConstant.min, bounds::kTorqueConstant.max);
  f.field(&RigParams::gear_ratio, "gear_ratio", "gearbox ratio N (46.85:1)").range(1.0, 1000.0);
  f.field(&RigParams::rotor_inertia, "rotor_inertia", "rotor inertia at the motor shaft; reflected as J_r N^2")
      .unit("kg m^2")
      .range(1e-9, 1e-3);
  f.field(&RigParams::gear_viscous, "gear_viscous", "viscous friction of motor and gear at the output (Table 4.4)")
      .unit("N m s/rad")
      .range(bounds::kViscous.min, bounds::kViscous.max);
  f.field(&RigParams::gear_coulomb, "gear_coulomb", "Coulomb friction of motor and gear at the output (Table 4.4)")
      .unit("N m")
      .range(0.0, 1.0);
  f.field(&RigParams::gear_friction_speed, "gear_friction_speed", "speed over which the gear's Coulomb friction rises (tanh)")
      .unit("rad/s")
      .range(1e-4, 10.0);
  f.field(&RigParams::torque_ripple, "torque_ripple",
          "relative amplitude of the motor torque ripple: k_i i (1 + a cos(n N th_m)); 0 = none")
      .range(0.0, 0.5);
  f.field(&RigParams::torque_ripple_per_rev, "torque_ripple_per_rev",
          "torque ripple cycles per motor shaft revolution (a brushed motor's commutations per turn)")
      .range(1.0, 1000.0);
  f.field(&RigParams::gear_stiffness, "gear_stiffness", "torsional stiffness of the gear train at the output")
      .unit("N m/rad")
      .range(0.1, 1e4);
  f.field(&RigParams::gear_damping, "gear_damping", "damping of the gear train while its teeth are in contact")
      .unit("N m s/rad")
      .range(0.0, 10.0);
  f.field(&RigParams::backlash, "backlash", "total play of the gear train at the output").unit("rad").range(0.0, 0.5);
  f.field(&RigParams::initial_play, "initial_play", "where the gear starts in its play (1: teeth in contact for driving forward)")
      .range(-1.0, 1.0);
  f.field(&RigParams::platform_mass, "platform_mass", "platform without beam and tip box (D.11)").unit("kg").range(0.1, 100.0);
  f.field(&RigParams::wheel_radius, "wheel_radius", "driving wheel radius (65 mm wheel)")
      .unit("m")
      .range(bounds::kWheelRadius.min, bounds::kWheelRadius.max);
  f.field(&RigParams::wheel_inertia, "wheel_inertia", "driving wheel's own inertia").unit("kg m^2").range(0.0, 0.1);
  f.field(&RigParams::gravity, "gravity", "gravitational acceleration")
      .unit("m/s^2")
      .range(bounds::kGravity.min, bounds::kGravity.max);
  f.field(&RigParams::rolling_static, "rolling_static", "breakaway rolling resistance torque / (m g R_w)").range(0.0, 1.0);
  f.field(&RigParams::rolling_coulomb, "rolling_coulomb", "sliding rolling resistance torque / (m g R_w)").range(0.0, 1.0);
  f.field(&RigParams::rolling_viscous, "rolling_viscous", "speed-proportional rolling resistance at the wheel")
      .unit("N m s/rad")
      .range(0.0, 1.0);
  f.field(&RigParams::stribeck_speed, "stribeck_speed", "speed over which breakaway friction falls to sliding friction")
      .unit("m/s")
      .range(1e-5, 1.0);
  f.field(&RigParams::cable_drag, "cable_drag", "umbilical cable drag per metre travelled (0: none)")
      .unit("N/m")
      .range(0.0, 100.0);
  f.field(&RigParams::youngs_modulus, "youngs_modulus", "beam Young's modulus E (Table 5.1; the calibration scales EI)")
      .unit("Pa")
      .range(bounds::kYoungsModulus.min, bounds::kYoungsModulus.max);
  f.field(&RigParams::beam_width, "beam_width", "beam width b").unit("m").range(bounds::kBeamWidth.min, bounds::kBeamWidth.max);
  f.field(&RigParams::beam_thickness, "beam_thickness", "beam thickness h (vibration across it)")
      .unit("m")
      .range(bounds::kBeamThickness.min, bounds::kBeamThickness.max);
  f.field(&RigParams::beam_length, "beam_length", "beam length L")
      .unit("m")
      .range(bounds::kBeamLength.min, bounds::kBeamLength.max);
  f.field(&RigParams::beam_density, "beam_density", "beam density rho")
      .unit("kg/m^3")
      .range(bounds::kBeamDensity.min, bounds::kBeamDensity.max);
  f.field(&RigParams::tip_mass, "tip_mass", "LED box and accelerometer at the tip").unit("kg").range(0.0, 10.0);
  f.field(&RigParams::payload, "payload", "payload at the tip (args.payload)")
      .unit("kg")
      .range(bounds::kPayload.min, bounds::kPayload.max);
  f.field(&RigParams::damping_ratio, "damping_ratio", "damping ratio of the first bending mode (D.12)").range(0.0, 0.9);
  f.field(&RigParams::damping_ratio_higher, "damping_ratio_higher", "damping ratio of the second and higher modes")
      .range(0.0, 0.9);
  f.field(&RigParams::softening, "softening",
          "fraction of the beam stiffness lost at large amplitude (frequency rises as it decays)")
      .range(0.0, 0.5);
  f.field(&RigParams::softening_amplitude, "softening_amplitude", "tip amplitude scale of the softening")
      .unit("m")
      .range(1e-4, 1.0);
  f.field(&RigParams::calibration_amplitude, "calibration_amplitude", "tip amplitude at which mode 1 has the table frequency")
      .unit("m")
      .range(0.0, 1.0);
  f.field(&RigParams::first_mode_frequency, "first_mode_frequency",
          "first bending mode at calibration_amplitude for the starting payload, clamped base; scales EI in place of "
          "the table (0: D.12's table); a payload changed mid-run keeps the EI")
      .unit("Hz")
      .range(0.0, 20.0);
  f.field(&RigParams::table_beam_mass, "table_beam_mass", "beam mass the frequency table adds the payload to (D.12: 0.107)")
      .unit("kg")
      .range(0.0, 10.0);
  f.field(&RigParams::step, "step", "fixed RK4 integration step").unit("s").range(1e-7, 1e-3);
  f.field(&RigParams::modes, "modes", "assumed bending modes of the beam").range(1, kMaxModes);
  f.field(&RigParams::table_mass, "table_mass",
          "beam + payload masses of the natural frequency table (D.12); empty: no calibration")
      .unit("kg")
      .range(0, 100);
  f.field(&RigParams::table_omega, "table_omega", "measured first-mode natural frequencies (D.12)")
      .unit("rad/s")
      .range(0.01, 1e5);
}

std::optional<FieldProblem> RigParams::validate() const {
  if (table_mass.size() != table_omega.size())
    return FieldProblem{"table_omega", "must have one frequency per table_mass entry (" + std::to_string(table_omega.size()) +
                                           " against " + std::to_string(table_mass.size()) + ")"};
  for (std::size_t i = 1; i < table_mass.size(); ++i) {
    if (!(table_mass[i] > table_mass[i - 1])) return FieldProblem{"table_mass", "must increase"};
  }
  if (!(rolling_static >= rolling_coulomb)) return FieldProblem{"rolling_static", "must be at least rolling_coulomb"};
  if (first_mode_frequency != 0.0 && first_mode_frequency < kMinFirstModeFrequency)
    return FieldProblem{"first_mode_frequency", "must be 0 (D.12's table) or at least " + format_number(kMinFirstModeFrequency) + " Hz"};
  // The fixed RK4 step against the fastest linear rates of the drive: the armature's R / L,
  // and the gear train in contact (gear_stiffness, gear_damping between the motor side
  // J_r N^2 and the wheel with the moving robot). The gear's smoothed Coulomb friction is
  // left out: bounded, it can only chatter within gear_friction_speed.
  const double rate_e = resistance / inductance;
  if (!(step * rate_e <= kMaxStepTimesRate))
    return FieldProblem{"step", "must be at most " + format_number(kMaxStepTimesRate) + " L / R = " +
                                    format_number(kMaxStepTimesRate / rate_e) +
                                    " s (inductance / resistance): a longer RK4 step makes the armature current diverge"};
  const double j_m = rotor_inertia * gear_ratio * gear_ratio;
  const double j_w = wheel_inertia + total_mass() * wheel_radius * wheel_radius;
  const double m = j_m * j_w / (j_m + j_w);
  const double c = (gear_damping + gear_viscous) / m, k = gear_stiffness / m;
  const double disc = c * c - 4.0 * k;
  const double rate_g = disc >= 0 ? 0.5 * (c + std::sqrt(disc)) : std::sqrt(k);
  if (!(step * rate_g <= kMaxStepTimesRate))
    return FieldProblem{"step", "must be at most " + format_number(kMaxStepTimesRate) + " / " + format_number(rate_g) +
                                    " 1/s = " + format_number(kMaxStepTimesRate / rate_g) +
                                    " s, the gear train's fastest rate in contact (gear_stiffness and gear_damping "
                                    "against rotor_inertia N^2): a longer RK4 step makes the drive diverge"};
  return std::nullopt;
}

}  // namespace tipcast::rig
