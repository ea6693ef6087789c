#include "tipcast/models/dc_motor.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tipcast/models/constant_bounds.hpp"

namespace tipcast::models {

void MotorConstants::describe(FieldList<MotorConstants>& f) {
  using namespace bounds;
  using P = MotorConstants;
  f.field(&P::ke, "ke", "back-EMF constant k_e (eq. 3.13, Table 4.4)").unit("V s/rad").range(kEmfConstant.min, kEmfConstant.max);
  f.field(&P::resistance, "resistance", "armature resistance R (eq. 3.15)").unit("ohm").range(kResistance.min, kResistance.max);
  f.field(&P::ki, "ki", "torque constant k_i (eq. 3.14)").unit("N m/A").range(kTorqueConstant.min, kTorqueConstant.max);
  f.field(&P::inductance, "inductance", "armature inductance L (eq. 3.15)").unit("H").range(kInductance.min, kInductance.max);
  f.field(&P::motor_inertia, "motor_inertia", "motor inertia J_m (Table 4.4; J = J_m + m R_w^2, eq. 3.49)")
      .unit("kg m^2")
      .range(1e-9, 100);
  f.field(&P::viscous, "viscous", "viscous friction coefficient v (eq. 3.18)").unit("N m s/rad").range(kViscous.min, kViscous.max);
}

namespace {

/// State vector for RK4: I, w_m, th_m, w_w, th_w.
struct X {
  double i, wm, thm, ww, thw;
  X operator+(const X& o) const { return {i + o.i, wm + o.wm, thm + o.thm, ww + o.ww, thw + o.thw}; }
  X operator*(double k) const { return {i * k, wm * k, thm * k, ww * k, thw * k}; }
};

double sign_or_zero(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

}  // namespace

DcMotor::DcMotor(DcMotorParams p) : p_(p), friction_(p.friction) {
  if (p_.inductance <= 0 || p_.resistance <= 0 || p_.inertia <= 0 || p_.max_step <= 0) {
    throw std::invalid_argument("DcMotor: inductance, resistance, inertia and max_step must be positive");
  }
  if (p_.gear && (p_.gear->ratio <= 0 || p_.gear->wheel_inertia <= 0)) {
    throw std::invalid_argument("DcMotor: gear ratio and wheel inertia must be positive");
  }
}

double DcMotor::steady_speed(double voltage, double load) const {
  const double drive = p_.ki * std::abs(voltage) / p_.resistance;  // stall torque
  const double resist = friction_.params().coulomb_torque + load;
  if (drive <= std::max(resist, friction_.params().static_torque + load)) return 0.0;
  const double w = (p_.ki * std::abs(voltage) - p_.resistance * resist) /
                   (p_.resistance * friction_.params().viscous + p_.ki * p_.ke);
  return std::copysign(w, voltage);
}

void DcMotor::step(double voltage, double load, double h) {
  if (!(h >= 0.0)) throw std::invalid_argument("DcMotor::step: negative step");
  const int n = std::max(1, static_cast<int>(std::ceil(h / p_.max_step - 1e-9)));
  for (int k = 0; k < n; ++k) rk4(voltage, load, h / n);
}

void DcMotor::rk4(double voltage, double load, double h) {
  const bool two_mass = p_.gear.has_value();
  const GearCoupling g = two_mass ? *p_.gear : GearCoupling{};
  // The sign of each motion is frozen over the sub-step; stuck bodies stay at rest.
  auto coupling = [&](const X& x) {
    return two_mass ? (g.stiffness * (x.thm - g.ratio * x.thw) + g.damping * (x.wm - g.ratio * x.ww)) /
                          (g.ratio * g.ratio)
                    : 0.0;
  };
  const double motor_applied = p_.ki * s_.current - coupling({s_.current, s_.speed, s_.angle, s_.wheel_speed, s_.wheel_angle});
  // A rigid drive carries the load on the shaft; at rest it resists like friction.
  const double shaft_hold = p_.friction.static_torque + (two_mass ? 0.0 : load);
  const bool motor_stuck = s_.speed == 0.0 && std::abs(motor_applied) <= shaft_hold;
  const double motor_dir = s_.speed != 0.0 ? sign_or_zero(s_.speed) : sign_or_zero(motor_applied);
  const double wheel_gamma = two_mass ? coupling({s_.current, s_.speed, s_.angle, s_.wheel_speed, s_.wheel_angle}) * g.ratio : 0.0;
  const bool wheel_stuck = two_mass && s_.wheel_speed == 0.0 && std::abs(wheel_gamma) <= load;
  const double wheel_dir = s_.wheel_speed != 0.0 ? sign_or_zero(s_.wheel_speed) : sign_or_zero(wheel_gamma);

  auto f = [&](const X& x) {
    X d{};
    d.i = (voltage - p_.resistance * x.i - p_.ke * x.wm) / p_.inductance;
    if (!motor_stuck) {
      double fr = p_.friction.viscous * x.wm;
      double level = p_.friction.coulomb_torque;
      if (p_.friction.stribeck_velocity > 0.0) {
        level += (p_.friction.static_torque - p_.friction.coulomb_torque) *
                 std::exp(-std::pow(std::abs(x.wm / p_.friction.stribeck_velocity), p_.friction.stribeck_exponent));
      }
      fr += level * motor_dir;
      const double shaft_load = two_mass ? coupling(x) : load * motor_dir;
      d.wm = (p_.ki * x.i - fr - shaft_load) / p_.inertia;
      d.thm = x.wm;
    }
    if (two_mass && !wheel_stuck) {
      d.ww = (coupling(x) * g.ratio - load * wheel_dir) / g.wheel_inertia;
      d.thw = x.ww;
    }
    return d;
  };
  const X x0{s_.current, s_.speed, s_.angle, s_.wheel_speed, s_.wheel_angle};
  const X k1 = f(x0);
  const X k2 = f(x0 + k1 * (h / 2));
  const X k3 = f(x0 + k2 * (h / 2));
  const X k4 = f(x0 + k3 * h);
  X x1 = x0 + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
  // A speed that would change sign has reached zero inside the step: friction and a
  // resisting load stop a body, they never reverse it.
  if (!motor_stuck && motor_dir != 0.0 && sign_or_zero(x1.wm) != motor_dir) x1.wm = 0.0;
  if (two_mass && !wheel_stuck && wheel_dir != 0.0 && sign_or_zero(x1.ww) != wheel_dir) x1.ww = 0.0;
  s_.accel = f(x1).wm;
  s_.current = x1.i;
  s_.speed = x1.wm;
  s_.angle = x1.thm;
  s_.wheel_speed = x1.ww;
  s_.wheel_angle = x1.thw;
}

}  // namespace tipcast::models
