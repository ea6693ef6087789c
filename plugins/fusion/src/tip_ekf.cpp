#include "tipcast/fusion/tip_ekf.hpp"

#include <algorithm>

namespace tipcast::fusion {

TipEkf::TipEkf(TipEkfParams p) : params_(p) {
  p_ = Mat2::Zero();
  p_(0, 0) = params_.initial_variance;
  p_(1, 1) = params_.initial_variance;
}

void TipEkf::propagate(Vec2& x, Mat2& p, double dt, double u, double accel_noise) {
  const double dt2 = dt * dt;
  x(0) += dt * x(1) + 0.5 * dt2 * u;
  x(1) += dt * u;
  // A P A' with A = [1 dt; 0 1], written out (the hot path runs at 11 kHz).
  const double p00 = p(0, 0) + dt * (p(1, 0) + p(0, 1)) + dt2 * p(1, 1);
  const double p01 = p(0, 1) + dt * p(1, 1);
  const double s2 = accel_noise * accel_noise;
  p(0, 0) = p00 + s2 * 0.25 * dt2 * dt2;
  p(0, 1) = p01 + s2 * 0.5 * dt2 * dt;
  p(1, 0) = p(0, 1);
  p(1, 1) += s2 * dt2;
}

void TipEkf::update(Vec2& x, Mat2& p, double z, double r) {
  const double s = p(0, 0) + r;
  const Vec2 k(p(0, 0) / s, p(1, 0) / s);
  x += k * (z - x(0));
  // Joseph form (I - K H) P (I - K H)' + K r K'.
  Mat2 ikh = Mat2::Identity();
  ikh(0, 0) -= k(0);
  ikh(1, 0) -= k(1);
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
  propagate(x_, p_, dt, u, params_.accel_noise);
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
  Vec2 x = it->x;
  Mat2 p = it->p;
  update(x, p, z, r);
  it->x = x;
  it->p = p;
  for (auto e = std::next(it); e != history_.end(); ++e) {
    propagate(x, p, e->dt, e->u, e->accel_noise);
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
