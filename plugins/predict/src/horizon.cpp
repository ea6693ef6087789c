#include "tipcast/predict/horizon.hpp"

#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "tipcast/models/linear_system.hpp"

namespace tipcast::predict {

BeamHorizon::BeamHorizon(const BeamHorizonParams& p) : p_(p) {
  if (!(p.omega > 0) || !(p.zeta >= 0) || !(p.grid > 0) || !(p.horizon >= 0))
    throw std::invalid_argument("beam horizon: omega and grid must be positive, zeta and horizon not negative");
  a_c_ << 0.0, 1.0, -p.omega * p.omega, -2.0 * p.zeta * p.omega;
  b_c_ << 0.0, p.kappa;
  const auto d = models::discretize_zoh(a_c_, b_c_, p.grid);
  phi_ = d.Ad;
  gamma_ = d.Bd;
  j_ = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(p.horizon / p.grid)));
  phi_j_ = Mat2::Identity();
  for (std::size_t i = 0; i < j_; ++i) phi_j_ = phi_ * phi_j_;
  phi_j_gamma_ = phi_j_ * gamma_;
}

Mat2 BeamHorizon::transition(double seconds) const { return (a_c_ * seconds).exp(); }

Vec2 BeamHorizon::naive_forcing(const std::deque<double>& window) const {
  // sum_{n=1..j} Phi^(n-1) Gamma a(k+j-n): the newest acceleration gets Phi^0.
  Vec2 s = Vec2::Zero();
  Mat2 power = Mat2::Identity();
  for (std::size_t n = 1; n <= window.size(); ++n) {
    s += power * gamma_ * window[window.size() - n];
    power = phi_ * power;
  }
  return s;
}

void BeamHorizon::reset(std::deque<double> window) {
  if (window.size() != j_) throw std::invalid_argument("beam horizon: the window must hold j accelerations");
  window_ = std::move(window);
  s_ = naive_forcing(window_);
  since_seed_ = 0;
}

void BeamHorizon::advance(double a_next) {
  const double oldest = window_.front();
  window_.pop_front();
  window_.push_back(a_next);
  if (++since_seed_ >= kReseed) {
    s_ = naive_forcing(window_);
    since_seed_ = 0;
  } else {
    s_ = phi_ * s_ + gamma_ * a_next - phi_j_gamma_ * oldest;
  }
}

ModelLookahead::ModelLookahead(const models::MflmParams& p, Schedule voltage, double grid)
    : model_(p), voltage_(std::move(voltage)), grid_(grid) {
  if (!(grid > 0)) throw std::invalid_argument("model lookahead: grid must be positive");
  accel_.push_back(0.0);
  deflection_.push_back(model_.state().deflection);
  states_.push_back(model_.state());
}

void ModelLookahead::hold_voltage(std::size_t k, double v) {
  voltage_ = [v](double) { return v; };
  redo_after(k);
}

void ModelLookahead::hold_voltage_then(std::size_t k, double v, const Schedule& planned) {
  const double edge = static_cast<double>(k + 1) * grid_;
  voltage_ = [v, edge, planned](double t) { return t < edge ? v : planned(t); };
  redo_after(k);
}

void ModelLookahead::redo_after(std::size_t k) {
  if (k < first_) k = first_;
  const std::size_t keep = k - first_ + 1;
  if (accel_.size() > keep) {
    accel_.resize(keep);
    deflection_.resize(keep);
    states_.resize(keep);
    model_.reset(states_.back());
  }
}

void ModelLookahead::extend_to(std::size_t k) {
  while (first_ + accel_.size() <= k) {
    const std::size_t next = first_ + accel_.size();
    // The voltage over [t(next-1), t(next)) is held at its value in the middle.
    const double v = voltage_((static_cast<double>(next) - 0.5) * grid_);
    model_.advance(v, grid_);
    accel_.push_back(model_.acceleration());
    deflection_.push_back(model_.state().deflection);
    states_.push_back(model_.state());
  }
}

double ModelLookahead::acceleration(std::size_t k) {
  if (k < first_) throw std::out_of_range("model lookahead: grid point already forgotten");
  extend_to(k);
  return accel_[k - first_];
}

double ModelLookahead::deflection(std::size_t k) {
  if (k < first_) throw std::out_of_range("model lookahead: grid point already forgotten");
  extend_to(k);
  return deflection_[k - first_];
}

void ModelLookahead::forget_before(std::size_t k) {
  while (first_ < k && accel_.size() > 1) {
    accel_.pop_front();
    deflection_.pop_front();
    states_.pop_front();
    ++first_;
  }
}

}  // namespace tipcast::predict
