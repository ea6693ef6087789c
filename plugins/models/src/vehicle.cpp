#include "tipcast/models/vehicle.hpp"

namespace tipcast::models {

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
