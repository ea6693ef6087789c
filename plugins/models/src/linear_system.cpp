#include "tipcast/models/linear_system.hpp"

#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace tipcast::models {

DiscreteStep discretize_zoh(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, double h) {
  const Eigen::Index n = A.rows(), m = B.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + m, n + m);
  M.topLeftCorner(n, n) = A * h;
  M.topRightCorner(n, m) = B * h;
  const Eigen::MatrixXd E = M.exp();
  return DiscreteStep{E.topLeftCorner(n, n), E.topRightCorner(n, m)};
}

LinearSystem::LinearSystem(Eigen::MatrixXd A, Eigen::MatrixXd B) : A_(std::move(A)), B_(std::move(B)) {
  if (A_.rows() != A_.cols() || B_.rows() != A_.rows()) throw std::invalid_argument("LinearSystem: A must be n x n and B n x m");
}

const DiscreteStep& LinearSystem::step_for(double h) const {
  auto it = cache_.find(h);
  if (it != cache_.end()) return it->second;
  // Irregular step lengths (event times inside a step) would grow the cache without bound.
  if (cache_.size() > 64) cache_.clear();
  return cache_.emplace(h, discretize_zoh(A_, B_, h)).first->second;
}

Eigen::VectorXd LinearSystem::advance(const Eigen::VectorXd& x, const Eigen::VectorXd& u, double h) const {
  if (h <= 0.0) return x;
  const DiscreteStep& s = step_for(h);
  return s.Ad * x + s.Bd * u;
}

}  // namespace tipcast::models
