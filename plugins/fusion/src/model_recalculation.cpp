#include "tipcast/fusion/model_recalculation.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Dense>

namespace tipcast::fusion {

ModelRecalculation::ModelRecalculation(double omega) : omega_(omega), window_(2.0 * std::numbers::pi / omega) {
  if (!(omega > 0) || !std::isfinite(omega)) throw std::invalid_argument("model recalculation: the beam frequency must be positive");
}

void ModelRecalculation::add_model(Time t, double w) {
  if (!model_.empty() && t <= model_.back().first) return;  // the model runs forward only
  model_.emplace_back(t, w);
  last_model_ = w;
  const Time keep = seconds_to_time(2.0 * window_ + 0.5);
  while (model_.size() > 2 && t - model_.front().first > keep) model_.pop_front();
}

std::optional<double> ModelRecalculation::model_at(Time t) const {
  if (model_.empty() || t < model_.front().first) return std::nullopt;
  if (t >= model_.back().first) return model_.back().second;
  std::size_t lo = 0, hi = model_.size() - 1;  // model_[lo].t <= t < model_[hi].t
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (model_[mid].first <= t ? lo : hi) = mid;
  }
  const auto& a = model_[lo];
  const auto& b = model_[hi];
  const double f = time_to_seconds(t - a.first) / time_to_seconds(b.first - a.first);
  return a.second + f * (b.second - a.second);
}

void ModelRecalculation::add_camera(Time t, double z) {
  const auto m = model_at(t);
  if (!m) return;
  frames_.emplace_back(t, z - *m);
  const Time keep = seconds_to_time(window_);
  Time newest = frames_.back().first;
  for (const auto& f : frames_) newest = std::max(newest, f.first);
  while (!frames_.empty() && newest - frames_.front().first > keep) frames_.pop_front();
  if (!fitted_ || time_to_seconds(newest - last_fit_) >= window_) refit(newest);
}

void ModelRecalculation::refit(Time now) {
  if (frames_.size() < 4) return;  // three unknowns: a fit needs more than three frames
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& [t, e] : frames_) {
    const double ph = omega_ * time_to_seconds(t - now);
    const Eigen::Vector3d row(1.0, std::cos(ph), std::sin(ph));
    a += row * row.transpose();
    b += row * e;
  }
  const Eigen::Vector3d x = a.ldlt().solve(b);
  if (!x.allFinite()) return;
  offset_ = x(0);
  cos_ = x(1);
  sin_ = x(2);
  fit_origin_ = now;
  last_fit_ = now;
  fitted_ = true;
}

std::optional<double> ModelRecalculation::at(Time t) const {
  if (!last_model_) return std::nullopt;
  if (!fitted_) return last_model_;
  const double ph = omega_ * time_to_seconds(t - fit_origin_);
  return *last_model_ + offset_ + cos_ * std::cos(ph) + sin_ * std::sin(ph);
}

}  // namespace tipcast::fusion
