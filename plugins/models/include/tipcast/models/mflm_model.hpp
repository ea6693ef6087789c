// The thesis's model of the mobile flexible-link manipulator (sections 3.4.1 d and 3.6,
// Appendix D.11): the platform of eq. 3.48 driving the beam of eq. 3.128.
//
// Platform (eq. 3.48, two inputs as in D.11: the voltage V and the load torque T):
//   L dI/dt = V - R I - k_e w          J dw/dt = k_i I - v w - T sign(w)
//   J = J_m + (m_platform + m_p) R_w^2                                   (eq. 3.49)
//   T = 0.00252 + tau_t(a_load)   tau_t of eq. 3.39 at D.11's a_load = 0.05 m/s^2
//   v_platform = w R_w (eq. 3.50), a = R_w dw/dt
// D.11 feeds T as a constant input to the linear transfer function, which drives the
// platform backwards whenever k_i V / R < T. With `dead_zone` (the default) T resists
// motion and holds the platform at rest until k_i I exceeds it (eq. 3.19, Fig. 3.19).
// Like D.11 the model has no gear ratio: w is the driving wheel's speed.
//
// Beam (eq. 3.128, with the damping D of Table 5.1 added, c w'):
//   M w'' + c w' + K w = m a,  M = rho A L (6 pi - 16)/(4 pi) + m_p,
//   K = E I pi^4 / (32 L^3),  m = m_p + rho A L
// w > 0 is the deflection the platform's acceleration a > 0 causes (the tip lags).
// D.11 builds this transfer function as m / (M s + K), first order in s; the equation is
// second order and is used here.
//
// State [I, w, d, w_tip, w_tip'] is advanced exactly: the dynamics are linear between
// stick/slip events, so each stretch uses the matrix exponential, and the events (the
// breakaway current, the speed reaching zero) are located inside the step.
#pragma once

#include <optional>

#include <Eigen/Dense>

#include "tipcast/models/beam.hpp"
#include "tipcast/models/dc_motor.hpp"
#include "tipcast/models/linear_system.hpp"
#include "tipcast/models/vehicle.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::models {

/// The load torque T of eq. 3.48 as D.11 builds it, and how it acts.
struct LoadTorqueParams {
  double extra_load_torque = 0.00252;  ///< constant torque D.11 adds to tau_t, N m
  double load_accel = 0.05;            ///< acceleration D.11 evaluates tau_t at, m/s^2
  /// T resists motion and holds the platform at rest (Fig. 3.19); false: D.11's bare
  /// linear transfer function, T a constant input.
  bool dead_zone = true;

  /// extra_load_torque, load_accel, dead_zone.
  static void describe(FieldList<LoadTorqueParams>& f);
};

/// Every constant of the model, in parts; the parts' describe() name them as pipelines
/// and preset files do (presets/thesis.yaml holds the defaults).
struct MflmParams {
  MotorConstants motor;         ///< Table 4.4, at the driving wheel
  LoadTorqueParams load;        ///< D.11
  VehicleParams vehicle;        ///< vehicle.mass without payload
  BeamParams beam;              ///< beam.payload is the tip payload

  /// The motor's, the load torque's, the vehicle's and the beam's fields, then `payload`.
  static void describe(FieldList<MflmParams>& f);
  /// The parts' own checks (VehicleParams::validate).
  std::optional<FieldProblem> validate() const;
};

struct MflmState {
  double current = 0.0;     ///< I, A
  double speed = 0.0;       ///< w, rad/s
  double position = 0.0;    ///< d, m
  double deflection = 0.0;  ///< w_tip, m
  double deflection_rate = 0.0;  ///< m/s
};

class MflmModel {
 public:
  explicit MflmModel(MflmParams p = {});
  /// Advances by h seconds with the voltage held at `voltage` (zero-order hold).
  void advance(double voltage, double h);
  const MflmState& state() const { return state_; }
  void reset(const MflmState& s = {});

  double velocity() const { return state_.speed * params_.vehicle.wheel_radius; }
  /// Platform acceleration now, for the voltage of the last step.
  double acceleration() const;
  bool at_rest() const { return stuck_; }

  /// Derived constants.
  double total_inertia() const { return inertia_; }
  double load_torque() const { return load_; }
  double beam_modal_mass() const { return modal_mass_; }
  double beam_stiffness() const { return beam_k_; }
  double beam_forcing_mass() const { return forcing_mass_; }
  /// Steady velocity for a constant voltage (0 inside the dead zone), m/s.
  double steady_velocity(double voltage) const;
  const MflmParams& params() const { return params_; }

 private:
  Eigen::VectorXd vec() const;
  void set(const Eigen::VectorXd& x);
  MflmParams params_;
  double inertia_, load_, modal_mass_, beam_k_, forcing_mass_;
  LinearSystem moving_, stuck_system_;
  MflmState state_;
  bool stuck_ = true;
  double direction_ = 1.0;
  double last_voltage_ = 0.0;
};

/// Throws std::invalid_argument "NAME: why" for the first constant outside its range (or
/// a combination validate() refuses): tipcast::require_valid_fields.
void validate(const MflmParams& p);

}  // namespace tipcast::models
