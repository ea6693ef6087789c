#include "tipcast/models/vehicle.hpp"

#include <cmath>
#include <string>

#include "tipcast/models/constant_bounds.hpp"

namespace tipcast::models {

void VehicleParams::describe(FieldList<VehicleParams>& f) {
  using P = VehicleParams;
  f.field(&P::mass, "mass", "platform plus manipulator mass, without payload (D.11)").unit("kg").range(1e-6, 1e4);
  f.field(&P::gravity, "gravity", "gravitational acceleration g")
      .unit("m/s^2")
      .range(bounds::kGravity.min, bounds::kGravity.max);
  f.field(&P::mu_drive, "mu_drive", "adhesion coefficient of the driving wheel mu_d (eq. 3.32, Table 5.3)").range(0, 10);
  f.field(&P::mu_caster, "mu_caster", "caster axle friction coefficient mu_a (eq. 3.35, Table 5.3)").range(0, 10);
  f.field(&P::x_rear, "x_rear", "x1: centre of gravity to rear wheels").unit("m").range(0, 100);
  f.field(&P::x_front, "x_front", "x2: centre of gravity to front wheel").unit("m").range(0, 100);
  f.field(&P::wheelbase, "wheelbase", "l: front to rear wheels").unit("m").range(1e-6, 100);
  f.field(&P::cg_height, "cg_height", "h: ground to centre of gravity").unit("m").range(0, 100);
  f.field(&P::wheel_radius, "wheel_radius", "R_w: driving wheel radius (65 mm diameter)")
      .unit("m")
      .range(bounds::kWheelRadius.min, bounds::kWheelRadius.max);
  f.field(&P::caster_radius, "caster_radius", "caster wheel radius as D.11 uses it (0.02; Table 5.3 lists 20 mm diameter)")
      .unit("m")
      .range(0, 10);
  f.field(&P::axle_radius, "axle_radius", "caster axle radius as D.11 uses it (0.004; Table 5.3 lists 4 mm diameter)")
      .unit("m")
      .range(0, 10);
}

std::optional<FieldProblem> VehicleParams::validate() const {
  if (std::abs(x_rear + x_front - wheelbase) > kWheelbaseTolerance) {
    auto text = [](double v) { return param_value_text(ParamValue{v}); };
    return FieldProblem{"wheelbase", "must equal x_rear + x_front (" + text(x_rear) + " + " + text(x_front) +
                                         " m; eq. 3.26 balances the moments about them), got " + text(wheelbase) + " m"};
  }
  return std::nullopt;
}

WheelLoads wheel_loads(const VehicleParams& p, double accel) {
  const double weight = p.mass * p.gravity;
  const double longitudinal = p.mass * accel;  // F_t + F_w (eq. 3.25)
  WheelLoads n;
  n.front = (weight * p.x_rear - longitudinal * p.cg_height) / p.wheelbase;
  n.rear = (weight * p.x_front + longitudinal * p.cg_height) / p.wheelbase;
  n.rear_each = n.rear / 2.0;
  return n;
}

double traction_force(const VehicleParams& p, double accel) { return p.mu_drive * wheel_loads(p, accel).front; }

double front_wheel_torque(const VehicleParams& p, double accel) { return traction_force(p, accel) * p.wheel_radius; }

double virtual_radius(const VehicleParams& p) { return p.caster_radius - p.axle_radius; }

double caster_torque(const VehicleParams& p, double accel) {
  return wheel_loads(p, accel).rear_each * p.mu_caster * virtual_radius(p);
}

double total_wheel_torque(const VehicleParams& p, double accel) {
  return front_wheel_torque(p, accel) + 2.0 * caster_torque(p, accel);
}

double acceleration_torque(const VehicleParams& p, double accel) { return accel * p.mass * p.wheel_radius; }

double motor_torque(const VehicleParams& p, double accel, double motor_inertia, double motor_accel,
                    double friction_torque, double gear_ratio) {
  return motor_inertia * motor_accel + friction_torque +
         (total_wheel_torque(p, accel) + acceleration_torque(p, accel)) / gear_ratio;
}

}  // namespace tipcast::models
