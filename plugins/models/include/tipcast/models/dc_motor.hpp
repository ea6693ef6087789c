// Brushed DC motor with friction and an optional two-mass gear coupling
// (thesis section 3.4.1 a, eq. 3.13-3.16 and 3.21-3.23).
//
//   L dI/dt  = V - R I - k_e w_m                                     (eq. 3.15)
//   J_m dw_m/dt = k_i I - T_fr(w_m) - T_coup - T_load                (eq. 3.16)
//   two-mass: T_coup = (K/eta^2)(th_m - eta th_w) + (D/eta^2)(w_m - eta w_w)   (eq. 3.21)
//             J_w dw_w/dt = K (th_m/eta - th_w) + D (w_m/eta - w_w) - T_wheel  (eq. 3.22)
//   rigid (no coupling): the load torque acts on the motor shaft directly.
//
// Friction is nonlinear (eq. 3.19-3.20), so this model integrates with classical RK4 on a
// fine internal step (default 20 us), with the stick rule applied at rest. It is the
// reference integrator the exact thesis platform model is checked against.
#pragma once

#include <optional>

#include "tipcast/models/friction.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::models {

/// The DC motor's constants as Table 4.4 gives them (eq. 3.13-3.18), the motor part of
/// MflmParams. They are referred to the driving wheel, the gearbox output: the thesis's
/// platform model (eq. 3.48, D.11) has no gear ratio, and Table 4.4 measured k_e and k_i
/// against the wheel's speed. (The rig's emf_constant, torque_constant and gear_viscous
/// are the same quantities: tipcast/models/constant_bounds.hpp.)
struct MotorConstants {
  double ke = 0.482;            ///< back-EMF constant, V s/rad (Table 4.4)
  double resistance = 4.36;     ///< R, ohm
  double ki = 0.1297;           ///< torque constant, N m/A
  double inductance = 0.0019;   ///< L, H
  /// J_m, kg m^2 (Table 4.4). Far larger than a small gear motor's rotor: with it the
  /// mechanical time constant J / (v + k_i k_e / R) is about 5.4 s.
  double motor_inertia = 0.08083;
  double viscous = 0.00102;     ///< v, N m s/rad

  /// ke, resistance, ki, inductance, motor_inertia, viscous.
  static void describe(FieldList<MotorConstants>& f);
};

struct GearCoupling {
  double stiffness = 50.0;    ///< K, N m/rad
  double damping = 0.05;      ///< D, N m s/rad
  double ratio = 46.85;       ///< eta (Table 4.4: 46.85:1)
  double wheel_inertia = 1e-4;  ///< J_w, kg m^2
};

/// The RK4 reference motor. Its constants default to Table 4.4's (MotorConstants); with a
/// `gear` they act on the motor shaft, before the gear, not at the wheel.
struct DcMotorParams {
  double ke = MotorConstants{}.ke;                ///< back-EMF constant, V s/rad
  double resistance = MotorConstants{}.resistance;  ///< R, ohm
  double ki = MotorConstants{}.ki;                ///< torque constant, N m/A
  double inductance = MotorConstants{}.inductance;  ///< L, H
  double inertia = MotorConstants{}.motor_inertia;  ///< J_m, kg m^2
  FrictionParams friction;
  std::optional<GearCoupling> gear;  ///< none: rigid shaft
  double max_step = 20e-6;   ///< internal RK4 step, s
};

struct DcMotorState {
  double current = 0.0;      ///< I, A
  double speed = 0.0;        ///< w_m, rad/s
  double angle = 0.0;        ///< th_m, rad
  double wheel_speed = 0.0;  ///< w_w, rad/s (two-mass only)
  double wheel_angle = 0.0;  ///< th_w, rad (two-mass only)
  double accel = 0.0;        ///< dw_m/dt of the last step's end, rad/s^2
};

class DcMotor {
 public:
  explicit DcMotor(DcMotorParams p = {});
  /// Advances by h seconds with voltage V and load torque `load` (N m, resisting, on the
  /// wheel for a two-mass drive, on the shaft otherwise) held constant.
  void step(double voltage, double load, double h);
  const DcMotorState& state() const { return s_; }
  void reset(DcMotorState s = {}) { s_ = s; }
  const DcMotorParams& params() const { return p_; }
  /// Steady-state speed of the rigid motor for voltage V and constant resisting load,
  /// 0 inside the dead zone: w = (k_i V - R (T_c + T_load)) / (R v + k_i k_e).
  double steady_speed(double voltage, double load) const;

 private:
  void rk4(double voltage, double load, double h);
  DcMotorParams p_;
  Friction friction_;
  DcMotorState s_;
};

}  // namespace tipcast::models
