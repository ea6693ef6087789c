#include "tipcast/rig/mflm_rig.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tipcast::rig {

VoltageFunction step_voltage(double voltage, double start, double duration) {
  return [=](double t) { return (t >= start && (duration < 0 || t < start + duration)) ? voltage : 0.0; };
}

MflmRig::MflmRig(const RigParams& params, VoltageFunction voltage, std::vector<Disturbance> disturbances)
    : p_(params), voltage_(std::move(voltage)) {
  if (!(p_.step > 0)) throw std::invalid_argument("step must be positive");
  h_ns_ = std::max<Time>(1, seconds_to_time(p_.step));
  h_ = time_to_seconds(h_ns_);
  for (const auto& d : disturbances) {
    if (d.kind == Disturbance::Kind::halt) halts_.push_back(d);
    if (d.kind == Disturbance::Kind::push) pushes_.push_back(d);
    if (d.kind == Disturbance::Kind::payload) payloads_.push_back(d);
  }
  std::stable_sort(payloads_.begin(), payloads_.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  rebuild();
  if (p_.first_mode_frequency > 0) ei_scale_ = beam_.stiffness_scale;
  x_[1] = 0.5 * p_.backlash * p_.initial_play;  // motor side within the play
  x_prev_ = x_;
}

void MflmRig::rebuild() {
  beam_ = build_beam(p_, ei_scale_);
  const int n = beam_.n;
  const double r = p_.wheel_radius;
  j_motor_ = p_.rotor_inertia * p_.gear_ratio * p_.gear_ratio;
  mass_ = p_.total_mass();
  j_wheel_ = p_.wheel_inertia + mass_ * r * r;
  t_static_ = p_.rolling_static * mass_ * p_.gravity * r;
  t_coulomb_ = p_.rolling_coulomb * mass_ * p_.gravity * r;
  Eigen::MatrixXd full(n + 1, n + 1);
  full(0, 0) = j_wheel_;
  full.block(0, 1, 1, n) = r * beam_.coupling.transpose();
  full.block(1, 0, n, 1) = r * beam_.coupling;
  full.block(1, 1, n, n) = beam_.mass;
  minv_full_ = full.inverse();
  minv_beam_ = Eigen::MatrixXd(beam_.mass).inverse();
}

double MflmRig::gear_torque(const State& x) const {
  const double play = 0.5 * p_.backlash;
  const double d = x[1] - x[3];
  if (d > play) return p_.gear_stiffness * (d - play) + p_.gear_damping * (x[2] - x[4]);
  if (d < -play) return p_.gear_stiffness * (d + play) + p_.gear_damping * (x[2] - x[4]);
  return 0.0;
}

void MflmRig::derivative(const State& x, const Forces& f, State& dx, double* base_acc, ModeVector* qdd_out) const {
  const int n = beam_.n;
  const double r = p_.wheel_radius;
  const double tg = gear_torque(x);
  dx[0] = (f.v_in - p_.resistance * x[0] - p_.emf_constant * x[2]) / p_.inductance;
  dx[1] = x[2];
  const double ripple =
      p_.torque_ripple == 0.0 ? 1.0 : 1.0 + p_.torque_ripple * std::cos(p_.torque_ripple_per_rev * p_.gear_ratio * x[1]);
  dx[2] = (p_.torque_constant * x[0] * ripple - tg - p_.gear_viscous * x[2] -
           p_.gear_coulomb * std::tanh(x[2] / p_.gear_friction_speed)) /
          j_motor_;
  const Eigen::Map<const ModeVector> q(x.data() + kFixed, n);
  const Eigen::Map<const ModeVector> qd(x.data() + kFixed + n, n);
  const ModeVector qq = -(beam_.damping * qd) - beam_.restoring(q);
  double aw = 0.0;
  ModeVector qdd(n);
  if (f.stuck) {
    qdd = minv_beam_ * qq;
  } else {
    const double ww = x[4];
    const double sgn = ww > 0 ? 1.0 : (ww < 0 ? -1.0 : dir_);
    const double vel = r * ww / p_.stribeck_speed;
    const double troll = sgn * (t_coulomb_ + (t_static_ - t_coulomb_) * std::exp(-vel * vel)) + p_.rolling_viscous * ww;
    const double tcable = sgn * r * p_.cable_drag * std::abs(r * x[3]);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxModes + 1, 1> rhs(n + 1);
    rhs(0) = tg - troll - tcable + r * f.push;
    rhs.tail(n) = qq;
    const auto acc = (minv_full_ * rhs).eval();
    aw = acc(0);
    qdd = acc.tail(n);
  }
  dx[3] = x[4];
  dx[4] = aw;
  for (int i = 0; i < n; ++i) {
    dx[kFixed + i] = x[kFixed + n + i];
    dx[kFixed + n + i] = qdd(i);
  }
  for (int i = kFixed + 2 * n; i < kStateSize; ++i) dx[i] = 0.0;
  if (base_acc) *base_acc = r * aw;
  if (qdd_out) *qdd_out = qdd;
}

double MflmRig::holding_torque(const State& x, double push) const {
  const int n = beam_.n;
  State held = x;
  held[4] = 0.0;
  const Eigen::Map<const ModeVector> q(held.data() + kFixed, n);
  const Eigen::Map<const ModeVector> qd(held.data() + kFixed + n, n);
  const ModeVector qdd = minv_beam_ * (-(beam_.damping * qd) - beam_.restoring(q));
  return gear_torque(held) + p_.wheel_radius * (push - beam_.coupling.dot(qdd));
}

double MflmRig::push_force(double t) const {
  double f = 0.0;
  for (const auto& d : pushes_) {
    if (t >= d.t && t < d.t + d.duration) f += d.value / d.duration;
  }
  return f;
}

bool MflmRig::halted(double t) const {
  for (const auto& d : halts_) {
    if (t >= d.t && t < d.t + d.duration) return true;
  }
  return false;
}

void MflmRig::step() {
  const double t0 = time_to_seconds(t_);
  const double tm = t0 + 0.5 * h_;
  const Forces f{voltage_(tm), push_force(tm), stuck_};
  State k1, k2, k3, k4, tmp;
  derivative(x_, f, k1);
  for (int i = 0; i < kStateSize; ++i) tmp[i] = x_[i] + 0.5 * h_ * k1[i];
  derivative(tmp, f, k2);
  for (int i = 0; i < kStateSize; ++i) tmp[i] = x_[i] + 0.5 * h_ * k2[i];
  derivative(tmp, f, k3);
  for (int i = 0; i < kStateSize; ++i) tmp[i] = x_[i] + h_ * k3[i];
  derivative(tmp, f, k4);
  x_prev_ = x_;
  step_stuck_ = stuck_;
  for (int i = 0; i < kStateSize; ++i) x_[i] += h_ / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  t_ += h_ns_;
  const double t1 = time_to_seconds(t_);

  while (next_payload_ < payloads_.size() && payloads_[next_payload_].t <= t1) {
    p_.payload = payloads_[next_payload_++].value;
    rebuild();
  }
  const double r = p_.wheel_radius;
  const double budget = t_static_ + r * p_.cable_drag * std::abs(r * x_[3]);
  if (held_forever_ || halted(t1)) {
    if (x_[4] != 0.0) {  // impulsive stop: the beam keeps its absolute momentum
      const int n = beam_.n;
      Eigen::Map<ModeVector> qd(x_.data() + kFixed + n, n);
      qd += minv_beam_ * beam_.coupling * (r * x_[4]);
      x_[4] = 0.0;
    }
    stuck_ = true;
  } else if (stuck_) {
    const double hold = holding_torque(x_, push_force(t1));
    if (std::abs(hold) > budget) {
      stuck_ = false;
      dir_ = hold > 0 ? 1.0 : -1.0;
    }
  } else if (x_[4] == 0.0 || x_[4] * x_prev_[4] < 0.0) {
    const double hold = holding_torque(x_, push_force(t1));
    if (std::abs(hold) <= budget) {
      stuck_ = true;
      x_[4] = 0.0;
    } else {
      dir_ = hold > 0 ? 1.0 : -1.0;
    }
  }
}

void MflmRig::advance_to(Time t) {
  while (t_ < t) step();
  // A state that has blown up (a combination validate() did not foresee) would make every
  // sensor walk an unbounded distance: say so and stop the run instead.
  for (const double v : x_) {
    if (!std::isfinite(v) || std::abs(v) > 1e12)
      throw std::runtime_error("the rig's integration diverged at t = " + std::to_string(time_to_seconds(t_)) +
                               " s: reduce `step` or check the rig's constants (inertias, stiffnesses)");
  }
}

RigTruth MflmRig::sample(Time t) const {
  State s;
  bool stuck = stuck_;
  if (t >= t_ || t_ == 0) {
    s = x_;
  } else {
    const double a = static_cast<double>(t - (t_ - h_ns_)) / static_cast<double>(h_ns_);
    for (int i = 0; i < kStateSize; ++i) s[i] = x_prev_[i] + a * (x_[i] - x_prev_[i]);
    stuck = step_stuck_;
  }
  const double ts = time_to_seconds(t);
  const Forces f{voltage_(ts), push_force(ts), stuck};
  State dx;
  double base_a = 0.0;
  ModeVector qdd;
  derivative(s, f, dx, &base_a, &qdd);
  const int n = beam_.n;
  const Eigen::Map<const ModeVector> q(s.data() + kFixed, n);
  const Eigen::Map<const ModeVector> qd(s.data() + kFixed + n, n);
  RigTruth out;
  out.tip_w = 0.0 - beam_.tip.dot(q);  // 0 - x: no negative zeros in recordings
  out.tip_w_dot = 0.0 - beam_.tip.dot(qd);
  out.tip_w_ddot = 0.0 - beam_.tip.dot(qdd);
  out.tip_tilt = beam_.tip_slope.dot(q);
  out.base_d = p_.wheel_radius * s[3];
  out.base_v = p_.wheel_radius * s[4];
  out.base_a = base_a;
  out.wheel_angle = s[3];
  out.motor_angle = s[1];
  out.current = s[0];
  out.voltage = f.v_in;
  out.stuck = stuck;
  return out;
}

void MflmRig::set_tip_deflection(double w) {
  const int n = beam_.n;
  // Static shape under a tip force: K q = F tip  =>  q = F K^-1 tip, scaled to u_tip = -w.
  const ModeVector shape = Eigen::MatrixXd(beam_.stiffness).inverse() * beam_.tip;
  const ModeVector q = shape * (-w / beam_.tip.dot(shape));
  for (int i = 0; i < n; ++i) {
    x_[kFixed + i] = q(i);
    x_[kFixed + n + i] = 0.0;
  }
  x_prev_ = x_;
}

}  // namespace tipcast::rig
