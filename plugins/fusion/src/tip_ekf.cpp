#include "tipcast/fusion/tip_ekf.hpp"

#include <algorithm>

#include <unsupported/Eigen/MatrixFunctions>

namespace tipcast::fusion {

TipEkf::TipEkf(TipEkfParams p) : params_(p) {
  p_ = Mat3::Zero();
  p_(0, 0) = params_.initial_variance;
  p_(1, 1) = params_.initial_variance;
  p_(2, 2) = params_.initial_bias * params_.initial_bias;
}

namespace {

// The filter's bias state is optional (TipEkfParams::bias_walk); without it its row and
// column of P stay zero, and the hot path at 11 kHz (and the replays of late frames) runs on
// the 2x2 block alone: kN is 2 or 3.
template <int kN>
void propagate_n(Vec3& x, Mat3& p, double dt, double u, double accel_noise, double bias_walk) {
  const double dt2 = dt * dt;
  const double a = u + x(2);  // the bias-corrected relative acceleration
  x(0) += dt * x(1) + 0.5 * dt2 * a;
  x(1) += dt * a;
  // F P F' with F = I + N (n01 = dt, n02 = dt^2/2, n12 = dt), written out: rows of F P, then
  // their products with F's rows.
  const double h = 0.5 * dt2;
  Mat3 r;
  for (int j = 0; j < kN; ++j) {
    r(0, j) = p(0, j) + dt * p(1, j) + (kN == 3 ? h * p(2, j) : 0.0);
    r(1, j) = p(1, j) + (kN == 3 ? dt * p(2, j) : 0.0);
    if constexpr (kN == 3) r(2, j) = p(2, j);
  }
  for (int i = 0; i < kN; ++i) {
    p(i, 0) = r(i, 0) + dt * r(i, 1) + (kN == 3 ? h * r(i, 2) : 0.0);
    p(i, 1) = r(i, 1) + (kN == 3 ? dt * r(i, 2) : 0.0);
    if constexpr (kN == 3) p(i, 2) = r(i, 2);
  }
  const double s2 = accel_noise * accel_noise;
  p(0, 0) += s2 * 0.25 * dt2 * dt2;
  p(0, 1) += s2 * 0.5 * dt2 * dt;
  p(1, 0) = p(0, 1);
  p(1, 1) += s2 * dt2;
  if constexpr (kN == 3) p(2, 2) += bias_walk * bias_walk * dt;
}

template <int kN>
void update_n(Vec3& x, Mat3& p, double z, double r) {
  const double s = p(0, 0) + r;
  const Eigen::Matrix<double, kN, 1> p0 = p.col(0).head<kN>();
  const Eigen::Matrix<double, kN, 1> k = p0 / s;
  x.head<kN>() += k * (z - x(0));
  // Joseph form (I - K H) P (I - K H)' + K r K', expanded for H = [1 0 0]:
  // P - K p0' - p0 K' + K K' (p00 + r), p0 the first column of P.
  p.topLeftCorner<kN, kN>() += (k * k.transpose()) * s - k * p0.transpose() - p0 * k.transpose();
}

bool has_bias(const Vec3& x, const Mat3& p) { return x(2) != 0.0 || p(2, 2) != 0.0 || p(0, 2) != 0.0 || p(1, 2) != 0.0; }

}  // namespace

void TipEkf::propagate(Vec3& x, Mat3& p, double dt, double u, double accel_noise, double bias_walk) {
  if (bias_walk != 0.0 || has_bias(x, p)) propagate_n<3>(x, p, dt, u, accel_noise, bias_walk);
  else propagate_n<2>(x, p, dt, u, accel_noise, bias_walk);
}

void TipEkf::propagate_beam(Vec3& x, Mat3& p, double dt, double a, double noise, double bias_walk, const BeamModel& beam) {
  // [Phi Gamma; 0 1] = exp([A B; 0 0] dt), A = [0 1; -w^2 -2 z w], B = [0; kappa].
  Mat3 m = Mat3::Zero();
  m(0, 1) = 1.0;
  m(1, 0) = -beam.omega * beam.omega;
  m(1, 1) = -2.0 * beam.zeta * beam.omega;
  m(1, 2) = beam.kappa;
  const Mat3 e = (m * dt).exp();
  const Mat2 phi = e.topLeftCorner<2, 2>();
  x.head<2>() = phi * x.head<2>() + e.block<2, 1>(0, 2) * a;
  const Mat2 p2 = p.topLeftCorner<2, 2>();
  p.topLeftCorner<2, 2>() = phi * p2 * phi.transpose();
  const Vec2 cross = phi * p.block<2, 1>(0, 2);
  p.block<2, 1>(0, 2) = cross;
  p.block<1, 2>(2, 0) = cross.transpose();
  const double dt2 = dt * dt, s2 = noise * noise;
  p(0, 0) += s2 * 0.25 * dt2 * dt2;
  p(0, 1) += s2 * 0.5 * dt2 * dt;
  p(1, 0) = p(0, 1);
  p(1, 1) += s2 * dt2;
  p(2, 2) += bias_walk * bias_walk * dt;
}

void TipEkf::update(Vec3& x, Mat3& p, double z, double r) {
  if (has_bias(x, p)) update_n<3>(x, p, z, r);
  else update_n<2>(x, p, z, r);
}

void TipEkf::step(Time t, double u, double fill_z, double fill_r, const BeamModel& beam) {
  if (!started_) {
    started_ = true;
    t_ = t;
    history_.push_back({t, 0.0, u, fill_z, fill_r, params_.accel_noise, beam, {}, x_, p_});
    return;
  }
  const double dt = time_to_seconds(t - t_);
  if (beam.active()) propagate_beam(x_, p_, dt, u, params_.accel_noise, params_.bias_walk, beam);
  else propagate(x_, p_, dt, u, params_.accel_noise, params_.bias_walk);
  if (fill_r > 0) update(x_, p_, fill_z, fill_r);
  t_ = t;
  history_.push_back({t, dt, u, fill_z, fill_r, params_.accel_noise, beam, {}, x_, p_});
  trim();
}

CameraResult TipEkf::camera(Time t_capture, double z, double r) {
  if (history_.empty()) return CameraResult::before_start;
  // The step nearest the capture time (steps are 91 us apart at 11 kHz); the oldest kept
  // step has no state before it to replay from.
  auto it = std::lower_bound(history_.begin(), history_.end(), t_capture, [](const Entry& e, Time v) { return e.t < v; });
  if (it == history_.end()) {
    it = std::prev(history_.end());
  } else if (it != history_.begin() && (it->t - t_capture) > (t_capture - std::prev(it)->t)) {
    it = std::prev(it);
  }
  if (it == history_.begin()) return CameraResult::too_old;
  for (const Frame& f : it->frames)
    if (f.t_capture == t_capture) return CameraResult::duplicate;
  it->frames.push_back({t_capture, z, r});
  // Redo the steps from there on with every frame they hold: a frame older than one applied
  // before it (out of order) keeps the newer one's information.
  Vec3 x = std::prev(it)->x;
  Mat3 p = std::prev(it)->p;
  for (auto e = it; e != history_.end(); ++e) {
    if (e->beam.active()) propagate_beam(x, p, e->dt, e->u, e->accel_noise, params_.bias_walk, e->beam);
    else propagate(x, p, e->dt, e->u, e->accel_noise, params_.bias_walk);
    if (e->fill_r > 0) update(x, p, e->fill_z, e->fill_r);
    for (const Frame& f : e->frames) update(x, p, f.z, f.r);
    e->x = x;
    e->p = p;
  }
  x_ = x;
  p_ = p;
  return CameraResult::applied;
}

void TipEkf::trim() {
  const Time keep = seconds_to_time(params_.frames.history);
  while (history_.size() > 2 && t_ - history_.front().t > keep) history_.pop_front();
}

}  // namespace tipcast::fusion
