// Wheels and vehicle of the three-wheeled platform (thesis section 3.4.1 b-c,
// eq. 3.24-3.41, 3.50; Table 5.3 and the constants of Appendix D.11).
//
// One driven front wheel with a tyre, two free caster wheels at the rear; motion is
// longitudinal on flat ground. Forces in N, torques in N m at the wheel.
#pragma once

#include <optional>

#include "tipcast/sdk/params.hpp"

namespace tipcast::models {

struct VehicleParams {
  double mass = 1.414333;      ///< platform + manipulator, kg (D.11: 1.3072 + 0.107133)
  double gravity = 9.81;       ///< m/s^2
  double mu_drive = 0.086;     ///< adhesion coefficient of the driving wheel, mu_d (Table 5.3)
  double mu_caster = 0.03;     ///< caster axle friction coefficient, mu_a (Table 5.3)
  double x_rear = 0.09;        ///< x1, centre of gravity to rear wheels, m
  double x_front = 0.14;       ///< x2, centre of gravity to front wheel, m
  double wheelbase = 0.23;     ///< l, m
  double cg_height = 0.045;    ///< h, m
  double wheel_radius = 0.0325;  ///< R_w, front wheel (65 mm diameter), m
  /// Caster wheel and axle radii as Appendix D.11 uses them (0.02 and 0.004 m). Table 5.3
  /// gives 20 mm and 4 mm as *diameters*; D.11 takes them as radii. The thesis preset
  /// keeps D.11's values because its platform model (and quoted velocities) rest on them.
  double caster_radius = 0.02;
  double axle_radius = 0.004;

  /// mass, gravity, mu_drive, mu_caster, x_rear, x_front, wheelbase, cg_height,
  /// wheel_radius, caster_radius, axle_radius.
  static void describe(FieldList<VehicleParams>& f);
  /// The wheelbase is the two distances from the centre of gravity: l = x1 + x2 (the
  /// moment balance of eq. 3.26-3.30 rests on it), within kWheelbaseTolerance.
  std::optional<FieldProblem> validate() const;
  static constexpr double kWheelbaseTolerance = 1e-6;  ///< m
};

struct WheelLoads {
  double front = 0.0;       ///< N_vf (eq. 3.29)
  double rear = 0.0;        ///< N_vr, both rear wheels (eq. 3.30)
  double rear_each = 0.0;   ///< N_vrr = N_vrl (eq. 3.31)
};

/// Normal forces for a platform accelerating at `accel`, with F_t + F_w = m a (eq. 3.25).
WheelLoads wheel_loads(const VehicleParams& p, double accel);
/// Traction force of the front wheel, F_t = mu_d N_vf (eq. 3.32).
double traction_force(const VehicleParams& p, double accel);
/// Front wheel torque tau_f = F_t R_w (eq. 3.33).
double front_wheel_torque(const VehicleParams& p, double accel);
/// Virtual radius R_v = R_w - R_a of a caster (eq. 3.34).
double virtual_radius(const VehicleParams& p);
/// Torque at one caster tau_c = N_vrr mu_a R_v (eq. 3.35).
double caster_torque(const VehicleParams& p, double accel);
/// Total wheel torque tau_t = tau_f + 2 tau_c (eq. 3.39); D.11's Tm.
double total_wheel_torque(const VehicleParams& p, double accel);
/// Acceleration torque tau_acc = m a R_w (eq. 3.40).
double acceleration_torque(const VehicleParams& p, double accel);
/// Motor torque needed, eq. 3.41: J_m dw/dt + T_fr + (tau_t + tau_acc) / eta.
double motor_torque(const VehicleParams& p, double accel, double motor_inertia, double motor_accel,
                    double friction_torque, double gear_ratio);
/// Platform velocity from the wheel's angular velocity, v = w R_w (eq. 3.50).
inline double platform_velocity(const VehicleParams& p, double wheel_speed) { return wheel_speed * p.wheel_radius; }

}  // namespace tipcast::models
