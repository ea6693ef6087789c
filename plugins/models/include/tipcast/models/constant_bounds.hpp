// The accepted range of each physical constant of the thesis models, in one place.
//
// The models (MflmParams and its parts) and the simulated rig (tipcast/rig/rig_params.hpp,
// which links this library) describe some of the same physical quantities under different
// parameter names; the names cannot change, but a quantity's bounds live here once:
//
//   quantity                      models name      rig name
//   back-EMF constant k_e         ke               emf_constant      (both at the wheel:
//   torque constant k_i           ki               torque_constant    the gearbox output)
//   armature resistance R         resistance       resistance
//   armature inductance L         inductance       inductance
//   viscous friction v            viscous          gear_viscous      (both at the output)
//   gravitational acceleration    gravity          gravity
//   driving wheel radius R_w      wheel_radius     wheel_radius
//   beam E, b, h, L, rho          youngs_modulus, beam_width, beam_thickness, beam_length,
//                                 density          (rig: beam_density)
//   tip payload m_p               payload          payload
//
// These are plausibility bounds (what a value of that quantity can be at all), not the
// thesis values. A component with a narrower working range (the rig's fixed RK4 step,
// say) keeps its own, narrower bound and says why beside it.
#pragma once

namespace tipcast::models {

struct Bounds {
  double min, max;  ///< inclusive
};

namespace bounds {
// DC motor (Table 4.4), referred to the driving wheel.
inline constexpr Bounds kEmfConstant{1e-6, 100};        ///< k_e, V s/rad
inline constexpr Bounds kResistance{1e-6, 1e4};         ///< R, ohm
inline constexpr Bounds kTorqueConstant{1e-6, 100};     ///< k_i, N m/A
inline constexpr Bounds kInductance{1e-9, 10};          ///< L, H
inline constexpr Bounds kViscous{0, 10};                ///< v, N m s/rad
// Vehicle (Table 5.3).
inline constexpr Bounds kGravity{0, 100};               ///< g, m/s^2
inline constexpr Bounds kWheelRadius{1e-6, 10};         ///< R_w, m
// Beam (Table 5.1) and tip.
inline constexpr Bounds kYoungsModulus{1, 1e13};        ///< E, Pa
inline constexpr Bounds kBeamWidth{1e-6, 10};           ///< b, m
inline constexpr Bounds kBeamThickness{1e-6, 10};       ///< h, m
inline constexpr Bounds kBeamLength{1e-6, 100};         ///< L, m
inline constexpr Bounds kBeamDensity{1, 1e5};           ///< rho, kg/m^3
inline constexpr Bounds kPayload{0, 10};                ///< m_p, kg
}  // namespace bounds

}  // namespace tipcast::models
