// Friction torque of the drive (thesis section 3.4.1 a, eq. 3.17-3.20).
//
//   moving:   T_fr = (T_c + (T_s - T_c) exp(-|w / v_s|^i)) sign(w) + v w      (eq. 3.20)
//   at rest:  the friction balances the applied torque up to the breakaway torque T_s
//             (the stick rule of eq. 3.19), so a drive at rest never creeps and a
//             resisting torque never drives it backwards (the dead zone of Fig. 3.19).
//
// With stribeck_velocity = 0 the Stribeck term vanishes and the model is Coulomb plus
// viscous, with breakaway at T_s (T_s = T_c gives eq. 3.19 exactly).
#pragma once

namespace tipcast::models {

struct FrictionParams {
  double static_torque = 0.00782;   ///< T_s, breakaway torque, N m (Table 4.4)
  double coulomb_torque = 0.00452;  ///< T_c, N m (Table 4.4)
  double viscous = 0.00102;         ///< v, N m s/rad (Table 4.4)
  double stribeck_velocity = 0.0;   ///< v_s, rad/s; 0 disables the Stribeck term
  double stribeck_exponent = 2.0;   ///< i of eq. 3.20
};

class Friction {
 public:
  explicit Friction(FrictionParams p = {}) : p_(p) {}
  /// Kinetic friction at speed w != 0 (eq. 3.20), opposing the motion.
  double kinetic(double w) const;
  /// True when a drive at rest with net applied torque `applied` stays at rest (eq. 3.19).
  bool sticks(double applied) const;
  const FrictionParams& params() const { return p_; }

 private:
  FrictionParams p_;
};

}  // namespace tipcast::models
