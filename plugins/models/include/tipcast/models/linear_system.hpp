// Exact zero-order-hold discretisation of a linear time-invariant system
//
//   x' = A x + B u,  u constant over a step of length h
//   x(t + h) = Ad x(t) + Bd u,  [Ad Bd; 0 I] = exp([A B; 0 0] h)
//
// through the matrix exponential (Eigen's MatrixFunctions), so a model advanced in steps
// of any length follows the continuous solution to rounding error, unlike forward Euler.
#pragma once

#include <Eigen/Dense>
#include <map>

namespace tipcast::models {

struct DiscreteStep {
  Eigen::MatrixXd Ad;
  Eigen::MatrixXd Bd;
};

/// exp of the augmented matrix for a step of `h` seconds.
DiscreteStep discretize_zoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double h);

/// A continuous LTI system with a cache of its discretisations by step length: models
/// advanced at a fixed rate compute the exponential once.
class LinearSystem {
 public:
  LinearSystem() = default;
  LinearSystem(Eigen::MatrixXd A, Eigen::MatrixXd B);
  /// x(t + h) for constant input u.
  Eigen::VectorXd advance(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double h) const;
  /// x'(t), for outputs that are derivatives (acceleration).
  Eigen::VectorXd derivative(const Eigen::VectorXd& x, const Eigen::VectorXd& u) const { return A_ * x + B_ * u; }
  const Eigen::MatrixXd& A() const { return A_; }
  const Eigen::MatrixXd& B() const { return B_; }

 private:
  const DiscreteStep& step_for(double h) const;
  Eigen::MatrixXd A_, B_;
  mutable std::map<double, DiscreteStep> cache_;
};

}  // namespace tipcast::models
