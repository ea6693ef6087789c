#include "tipcast/rig/rig_params.hpp"

namespace tipcast::rig {

const std::vector<RigConstant>& rig_constants() {
  static const std::vector<RigConstant> table = {
      {"inductance", "H", 1e-6, 1.0, "armature inductance L (Table 4.4)", &RigParams::inductance},
      {"resistance", "Ohm", 0.01, 1000.0, "armature resistance R (Table 4.4)", &RigParams::resistance},
      {"emf_constant", "V s/rad", 1e-4, 100.0, "back EMF constant k_e at the gear output (Table 4.4)", &RigParams::emf_constant},
      {"torque_constant", "N m/A", 1e-4, 100.0, "torque constant k_i at the gear output, gear efficiency included (Table 4.4)",
       &RigParams::torque_constant},
      {"gear_ratio", "", 1.0, 1000.0, "gearbox ratio N (46.85:1)", &RigParams::gear_ratio},
      {"rotor_inertia", "kg m^2", 1e-9, 1e-3, "rotor inertia at the motor shaft; reflected as J_r N^2", &RigParams::rotor_inertia},
      {"gear_viscous", "N m s/rad", 0.0, 1.0, "viscous friction of motor and gear at the output (Table 4.4)", &RigParams::gear_viscous},
      {"gear_coulomb", "N m", 0.0, 1.0, "Coulomb friction of motor and gear at the output (Table 4.4)", &RigParams::gear_coulomb},
      {"gear_friction_speed", "rad/s", 1e-4, 10.0, "speed over which the gear's Coulomb friction rises (tanh)",
       &RigParams::gear_friction_speed},
      {"gear_stiffness", "N m/rad", 0.1, 1e4, "torsional stiffness of the gear train at the output", &RigParams::gear_stiffness},
      {"gear_damping", "N m s/rad", 0.0, 10.0, "damping of the gear train while its teeth are in contact", &RigParams::gear_damping},
      {"backlash", "rad", 0.0, 0.5, "total play of the gear train at the output", &RigParams::backlash},
      {"initial_play", "", -1.0, 1.0, "where the gear starts in its play (1: teeth in contact for driving forward)",
       &RigParams::initial_play},
      {"platform_mass", "kg", 0.1, 100.0, "platform without beam and tip box (D.11)", &RigParams::platform_mass},
      {"wheel_radius", "m", 0.005, 0.5, "driving wheel radius (65 mm wheel)", &RigParams::wheel_radius},
      {"wheel_inertia", "kg m^2", 0.0, 0.1, "driving wheel's own inertia", &RigParams::wheel_inertia},
      {"gravity", "m/s^2", 0.0, 100.0, "gravitational acceleration", &RigParams::gravity},
      {"rolling_static", "", 0.0, 1.0, "breakaway rolling resistance torque / (m g R_w)", &RigParams::rolling_static},
      {"rolling_coulomb", "", 0.0, 1.0, "sliding rolling resistance torque / (m g R_w)", &RigParams::rolling_coulomb},
      {"rolling_viscous", "N m s/rad", 0.0, 1.0, "speed-proportional rolling resistance at the wheel", &RigParams::rolling_viscous},
      {"stribeck_speed", "m/s", 1e-5, 1.0, "speed over which breakaway friction falls to sliding friction", &RigParams::stribeck_speed},
      {"cable_drag", "N/m", 0.0, 100.0, "umbilical cable drag per metre travelled (0: none)", &RigParams::cable_drag},
      {"youngs_modulus", "Pa", 1e9, 1e12, "beam Young's modulus E (Table 5.1; the calibration scales EI)", &RigParams::youngs_modulus},
      {"beam_width", "m", 1e-4, 1.0, "beam width b", &RigParams::beam_width},
      {"beam_thickness", "m", 1e-5, 0.1, "beam thickness h (vibration across it)", &RigParams::beam_thickness},
      {"beam_length", "m", 0.01, 10.0, "beam length L", &RigParams::beam_length},
      {"beam_density", "kg/m^3", 1.0, 1e5, "beam density rho", &RigParams::beam_density},
      {"tip_mass", "kg", 0.0, 10.0, "LED box and accelerometer at the tip", &RigParams::tip_mass},
      {"payload", "kg", 0.0, 10.0, "payload at the tip (args.payload)", &RigParams::payload},
      {"damping_ratio", "", 0.0, 0.9, "damping ratio of the first bending mode (D.12)", &RigParams::damping_ratio},
      {"damping_ratio_higher", "", 0.0, 0.9, "damping ratio of the second and higher modes", &RigParams::damping_ratio_higher},
      {"softening", "", 0.0, 0.5, "fraction of the beam stiffness lost at large amplitude (frequency rises as it decays)",
       &RigParams::softening},
      {"softening_amplitude", "m", 1e-4, 1.0, "tip amplitude scale of the softening", &RigParams::softening_amplitude},
      {"calibration_amplitude", "m", 0.0, 1.0, "tip amplitude at which mode 1 has the table frequency",
       &RigParams::calibration_amplitude},
      {"table_beam_mass", "kg", 0.0, 10.0, "beam mass the frequency table adds the payload to (D.12: 0.107)",
       &RigParams::table_beam_mass},
      {"step", "s", 1e-7, 1e-3, "fixed RK4 integration step", &RigParams::step},
  };
  return table;
}

}  // namespace tipcast::rig
