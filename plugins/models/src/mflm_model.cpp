#include "tipcast/models/mflm_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace tipcast::models {

namespace {
constexpr int kI = 0, kW = 1, kD = 2, kTip = 3, kTipRate = 4;
double sign_of(double v) { return v < 0.0 ? -1.0 : 1.0; }
}  // namespace

void LoadTorqueParams::describe(FieldList<LoadTorqueParams>& f) {
  f.field(&LoadTorqueParams::extra_load_torque, "extra_load_torque", "constant torque added to tau_t (Appendix D.11: 0.00252)")
      .unit("N m")
      .range(0, 10);
  f.field(&LoadTorqueParams::load_accel, "load_accel", "acceleration the wheel torque tau_t is evaluated at (D.11: 0.05)")
      .unit("m/s^2")
      .range(-100, 100);
  f.field(&LoadTorqueParams::dead_zone, "dead_zone",
          "the load torque resists motion and holds the platform at rest (Fig. 3.19); false: bare linear eq. 3.48 as D.11");
}

void MflmParams::describe(FieldList<MflmParams>& f) {
  f.fields_of(&MflmParams::motor);
  f.fields_of(&MflmParams::load);
  f.fields_of(&MflmParams::vehicle);
  f.fields_of(&MflmParams::beam);
  TipPayload::describe_payload(f, &MflmParams::beam, static_cast<double BeamParams::*>(&BeamParams::payload));
}

std::optional<FieldProblem> MflmParams::validate() const { return vehicle.validate(); }

void validate(const MflmParams& p) { require_valid_fields(p); }

MflmModel::MflmModel(MflmParams p) : params_(p) {
  validate(params_);
  const double payload = params_.beam.payload;
  VehicleParams loaded = params_.vehicle;
  loaded.mass += payload;
  const double rw = loaded.wheel_radius;
  inertia_ = params_.motor.motor_inertia + loaded.mass * rw * rw;
  load_ = params_.load.extra_load_torque + total_wheel_torque(loaded, params_.load.load_accel);
  if (load_ < 0.0) throw std::invalid_argument("the load torque is negative: check the vehicle constants");

  const BeamParams& b = params_.beam;
  const BeamEquation beam = beam_equation(b);
  modal_mass_ = beam.modal_mass;
  beam_k_ = beam.stiffness;
  forcing_mass_ = beam.forcing_mass;

  const double R = params_.motor.resistance, L = params_.motor.inductance, ke = params_.motor.ke, ki = params_.motor.ki;
  const double J = inertia_, v = params_.motor.viscous, c = b.damping;
  // Inputs u = [V, T sign(w)].
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(5, 5), B = Eigen::MatrixXd::Zero(5, 2);
  A(kI, kI) = -R / L;
  A(kI, kW) = -ke / L;
  B(kI, 0) = 1.0 / L;
  A(kW, kI) = ki / J;
  A(kW, kW) = -v / J;
  B(kW, 1) = -1.0 / J;
  A(kD, kW) = rw;
  A(kTip, kTipRate) = 1.0;
  const double f = forcing_mass_ / modal_mass_;
  A(kTipRate, kI) = f * rw * ki / J;
  A(kTipRate, kW) = -f * rw * v / J;
  B(kTipRate, 1) = -f * rw / J;
  A(kTipRate, kTip) = -beam_k_ / modal_mass_;
  A(kTipRate, kTipRate) = -c / modal_mass_;
  moving_ = LinearSystem(A, B);

  // At rest the wheel, the position and the base acceleration are frozen at zero.
  Eigen::MatrixXd As = Eigen::MatrixXd::Zero(5, 5), Bs = Eigen::MatrixXd::Zero(5, 2);
  As(kI, kI) = -R / L;
  Bs(kI, 0) = 1.0 / L;
  As(kTip, kTipRate) = 1.0;
  As(kTipRate, kTip) = -beam_k_ / modal_mass_;
  As(kTipRate, kTipRate) = -c / modal_mass_;
  stuck_system_ = LinearSystem(As, Bs);
  reset();
}

void MflmModel::reset(const MflmState& s) {
  state_ = s;
  stuck_ = params_.load.dead_zone && s.speed == 0.0;
  direction_ = sign_of(s.speed);
}

Eigen::VectorXd MflmModel::vec() const {
  Eigen::VectorXd x(5);
  x << state_.current, state_.speed, state_.position, state_.deflection, state_.deflection_rate;
  return x;
}

void MflmModel::set(const Eigen::VectorXd& x) {
  state_.current = x(kI);
  state_.speed = x(kW);
  state_.position = x(kD);
  state_.deflection = x(kTip);
  state_.deflection_rate = x(kTipRate);
}

double MflmModel::acceleration() const {
  if (stuck_) return 0.0;
  const double dw = (params_.motor.ki * state_.current - params_.motor.viscous * state_.speed - direction_ * load_) / inertia_;
  return dw * params_.vehicle.wheel_radius;
}

double MflmModel::steady_velocity(double voltage) const {
  const double R = params_.motor.resistance, ki = params_.motor.ki;
  double torque = ki * std::abs(voltage) / R;  // stall torque
  if (params_.load.dead_zone && torque <= load_) return 0.0;
  const double w = (ki * std::abs(voltage) - R * load_) / (R * params_.motor.viscous + ki * params_.motor.ke);
  return std::copysign(w, voltage) * params_.vehicle.wheel_radius;
}

void MflmModel::advance(double voltage, double h) {
  if (!(h >= 0.0) || !std::isfinite(h)) throw std::invalid_argument("MflmModel::advance: bad step length");
  if (!std::isfinite(voltage)) throw std::invalid_argument("MflmModel::advance: voltage is not finite");
  last_voltage_ = voltage;
  Eigen::VectorXd x = vec();
  double remaining = h;
  const double R = params_.motor.resistance, L = params_.motor.inductance, ki = params_.motor.ki;
  // Each pass handles one stretch between events; a step holds at most a few.
  for (int guard = 0; guard < 16 && remaining > 0.0; ++guard) {
    if (!params_.load.dead_zone) {
      // D.11: the load torque is a fixed input, whatever the motion.
      x = moving_.advance(x, Eigen::Vector2d(voltage, load_), remaining);
      stuck_ = false;
      direction_ = 1.0;
      break;
    }
    if (stuck_) {
      const Eigen::Vector2d u(voltage, 0.0);
      // At rest I(t) = V/R + (I0 - V/R) exp(-R t / L); breakaway when k_i |I| > T.
      const double i_inf = voltage / R, i0 = x(kI);
      double t_break = -1.0;
      if (ki * std::abs(i0) > load_) {
        t_break = 0.0;
      } else if (ki * std::abs(i_inf) > load_) {
        const double target = std::copysign(load_ / ki, i_inf);
        const double ratio = (target - i_inf) / (i0 - i_inf);
        if (ratio > 0.0 && ratio <= 1.0) t_break = -(L / R) * std::log(ratio);
      }
      // At rest the wheel and the position are held exactly (no rounding creep).
      const double parked = x(kD);
      if (t_break < 0.0 || t_break >= remaining) {
        x = stuck_system_.advance(x, u, remaining);
        x(kW) = 0.0;
        x(kD) = parked;
        break;
      }
      x = stuck_system_.advance(x, u, t_break);
      x(kW) = 0.0;
      x(kD) = parked;
      stuck_ = false;
      direction_ = sign_of(x(kI));
      remaining -= t_break;
      continue;
    }
    const Eigen::Vector2d u(voltage, direction_ * load_);
    Eigen::VectorXd end = moving_.advance(x, u, remaining);
    if (direction_ * end(kW) > 0.0) {
      x = end;
      break;
    }
    // The speed reaches zero inside this stretch: find when, by bisection on the exact
    // solution (the speed is monotone near a stop, so the first crossing is bracketed).
    double lo = 0.0, hi = remaining;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (direction_ * moving_.advance(x, u, mid)(kW) > 0.0) lo = mid; else hi = mid;
    }
    x = moving_.advance(x, u, hi);
    x(kW) = 0.0;
    remaining -= hi;
    if (ki * std::abs(x(kI)) <= load_) {
      stuck_ = true;
    } else {
      direction_ = sign_of(x(kI));
    }
  }
  set(x);
}

}  // namespace tipcast::models
