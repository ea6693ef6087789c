#include "tipcast/fusion/tip_ekf.hpp"

#include <algorithm>

namespace tipcast::fusion {

TipEkf::TipEkf(TipEkfParams p) : params_(p) {
  p_ = Mat3::Zero();
  p_(0, 0) = params_.initial_variance;
  p_(1, 1) = params_.initial_variance;
  p_(2, 2) = params_.initial_bias * params_.initial_bias;
}

void TipEkf::propagate(Vec3& x, Mat3& p, double dt, double u, double accel_noise, double bias_walk) {
  const double dt2 = dt * dt;
  const double a = u + x(2);  // the bias-corrected relative acceleration
  x(0) += dt * x(1) + 0.5 * dt2 * a;
  x(1) += dt * a;
  Mat3 f = Mat3::Identity();
  f(0, 1) = dt;
  f(0, 2) = 0.5 * dt2;
  f(1, 2) = dt;
  p = f * p * f.transpose();
  const double s2 = accel_noise * accel_noise;
  p(0, 0) += s2 * 0.25 * dt2 * dt2;
  p(0, 1) += s2 * 0.5 * dt2 * dt;
  p(1, 0) = p(0, 1);
  p(1, 1) += s2 * dt2;
  p(2, 2) += bias_walk * bias_walk * dt;
}

void TipEkf::update(Vec3& x, Mat3& p, double z, double r) {
  const double s = p(0, 0) + r;
  const Vec3 k = p.col(0) / s;
  x += k * (z - x(0));
  // Joseph form (I - K H) P (I - K H)' + K r K'.
  Mat3 ikh = Mat3::Identity();
  ikh.col(0) -= k;
  p = ikh * p * ikh.transpose() + (k * k.transpose()) * r;
}

void TipEkf::step(Time t, double u, double fill_z, double fill_r) {
  if (!started_) {
    started_ = true;
    t_ = t;
    history_.push_back({t, 0.0, u, fill_z, fill_r, params_.accel_noise, x_, p_});
    return;
  }
  const double dt = time_to_seconds(t - t_);
  propagate(x_, p_, dt, u, params_.accel_noise, params_.bias_walk);
  if (fill_r > 0) update(x_, p_, fill_z, fill_r);
  t_ = t;
  history_.push_back({t, dt, u, fill_z, fill_r, params_.accel_noise, x_, p_});
  trim();
}

CameraResult TipEkf::camera(Time t_capture, double z, double r) {
  if (history_.empty() || t_capture < history_.front().t) return history_.empty() ? CameraResult::before_start : CameraResult::too_old;
  if (t_capture == last_camera_t_) return CameraResult::duplicate;
  last_camera_t_ = t_capture;
  // The step nearest the capture time (steps are 91 us apart at 11 kHz).
  auto it = std::lower_bound(history_.begin(), history_.end(), t_capture, [](const Entry& e, Time v) { return e.t < v; });
  if (it == history_.end()) {
    it = std::prev(history_.end());
  } else if (it != history_.begin() && (it->t - t_capture) > (t_capture - std::prev(it)->t)) {
    it = std::prev(it);
  }
  Vec3 x = it->x;
  Mat3 p = it->p;
  update(x, p, z, r);
  it->x = x;
  it->p = p;
  for (auto e = std::next(it); e != history_.end(); ++e) {
    propagate(x, p, e->dt, e->u, e->accel_noise, params_.bias_walk);
    if (e->fill_r > 0) update(x, p, e->fill_z, e->fill_r);
    e->x = x;
    e->p = p;
  }
  x_ = x;
  p_ = p;
  return CameraResult::applied;
}

void TipEkf::trim() {
  const Time keep = seconds_to_time(params_.history);
  while (history_.size() > 2 && t_ - history_.front().t > keep) history_.pop_front();
}

}  // namespace tipcast::fusion
