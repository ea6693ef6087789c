// The multisensor Kalman filter of thesis section 5.1.1 (eq. 5.1-5.7), for linear models.
//
//   prediction   x(k+1|k) = G x(k|k) + B u(k)                                    (5.6)
//                P(k+1|k) = G P(k|k) G' + Q                                       (5.7)
//   estimation   P^-1(k|k) = P^-1(k|k-1) + sum_i H_i' R_i^-1 H_i                  (5.5)
//                K_i = P(k|k) H_i' R_i^-1                                         (5.4)
//                x(k|k) = x(k|k-1) + sum_i K_i (z_i - H_i x(k|k-1))               (5.3)
//
// The thesis prints eq. 5.4 with a trailing H_i and eq. 5.5 with R_i' for R_i^-1; the
// information form needs K_i = P H_i' R_i^-1 and R_i^-1, as implemented here. The
// information-form update of N sensors at once equals N standard updates in sequence
// (a test checks it), so either can be used; `update_sequential` is the standard form.
#pragma once

#include <vector>

#include <Eigen/Dense>

namespace tipcast::fusion {

struct SensorMeasurement {
  Eigen::MatrixXd h;  ///< m x n
  Eigen::MatrixXd r;  ///< m x m
  Eigen::VectorXd z;  ///< m
};

class MultisensorKf {
 public:
  MultisensorKf(Eigen::VectorXd x0, Eigen::MatrixXd p0) : x_(std::move(x0)), p_(std::move(p0)) {}

  /// Eq. 5.6-5.7.
  void predict(const Eigen::MatrixXd& g, const Eigen::MatrixXd& b, const Eigen::VectorXd& u, const Eigen::MatrixXd& q) {
    x_ = g * x_ + b * u;
    p_ = g * p_ * g.transpose() + q;
  }
  /// Eq. 5.3-5.5: every sensor of one instant fused at once.
  void update_information(const std::vector<SensorMeasurement>& sensors) {
    if (sensors.empty()) return;
    Eigen::MatrixXd info = p_.inverse();
    for (const auto& s : sensors) info += s.h.transpose() * s.r.inverse() * s.h;
    const Eigen::MatrixXd p = info.inverse();
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(x_.size());
    for (const auto& s : sensors) dx += p * s.h.transpose() * s.r.inverse() * (s.z - s.h * x_);
    x_ += dx;
    p_ = 0.5 * (p + p.transpose());
  }
  /// The standard (covariance) form, one sensor after the other.
  void update_sequential(const std::vector<SensorMeasurement>& sensors) {
    for (const auto& s : sensors) {
      const Eigen::MatrixXd innovation_cov = s.h * p_ * s.h.transpose() + s.r;
      const Eigen::MatrixXd k = p_ * s.h.transpose() * innovation_cov.inverse();
      x_ += k * (s.z - s.h * x_);
      const Eigen::MatrixXd ikh = Eigen::MatrixXd::Identity(x_.size(), x_.size()) - k * s.h;
      p_ = ikh * p_ * ikh.transpose() + k * s.r * k.transpose();
    }
  }
  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return p_; }

 private:
  Eigen::VectorXd x_;
  Eigen::MatrixXd p_;
};

}  // namespace tipcast::fusion
