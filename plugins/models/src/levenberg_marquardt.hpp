// The models library's one nonlinear least-squares solver: Eigen's Levenberg-Marquardt
// (unsupported/Eigen/NonLinearOptimization, MINPACK's lmder), shared by the vibration fit
// (vibration_fit.cpp) and the motor identification (motor_identification.cpp).
//
// A problem is what Eigen::LevenbergMarquardt asks of a functor:
//   int values() const;                                          // residuals, m
//   int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f); // f = residuals at x, returns 0
//   int df(const Eigen::VectorXd& x, Eigen::MatrixXd& jac);       // m x n Jacobian at x, returns 0
// ModelResiduals below makes one from a model y ~ g(p) that computes values and Jacobian together.
#pragma once

#include <cmath>
#include <functional>
#include <limits>

#include <Eigen/Dense>
#include <unsupported/Eigen/NonLinearOptimization>

namespace tipcast::models::detail {

struct SolverOptions {
  int max_evaluations = 400;  ///< residual evaluations (MINPACK maxfev)
  double xtol = 1e-12;        ///< relative change of x that ends the search
  double ftol = 1e-12;        ///< relative reduction of the sum of squares that ends it
};

struct SolverResult {
  double rss = std::numeric_limits<double>::infinity();  ///< sum of squared residuals at x; infinite when not finite
  int evaluations = 0;                                   ///< residual evaluations of the search
  Eigen::LevenbergMarquardtSpace::Status status = Eigen::LevenbergMarquardtSpace::ImproperInputParameters;
};

/// Levenberg-Marquardt from x (replaced by the solution). The residuals are evaluated once
/// more at the end for the returned rss.
template <class Problem>
SolverResult minimize(Problem& problem, Eigen::VectorXd& x, const SolverOptions& options = {}) {
  SolverResult result;
  Eigen::LevenbergMarquardt<Problem> lm(problem);
  lm.parameters.maxfev = options.max_evaluations;
  lm.parameters.xtol = options.xtol;
  lm.parameters.ftol = options.ftol;
  result.status = lm.minimize(x);
  result.evaluations = static_cast<int>(lm.nfev);
  if (!x.allFinite()) return result;
  Eigen::VectorXd residual(problem.values());
  problem(x, residual);
  const double rss = residual.squaredNorm();
  if (std::isfinite(rss)) result.rss = rss;
  return result;
}

/// Residuals g(p) - y of a model that computes its values and Jacobian dg/dp in one call.
class ModelResiduals {
 public:
  using Model = std::function<void(const Eigen::VectorXd& p, Eigen::VectorXd& g, Eigen::MatrixXd& jac)>;

  ModelResiduals(Model model, const Eigen::VectorXd& y, Eigen::Index parameters)
      : model_(std::move(model)), y_(y), g_(y.size()), jac_(y.size(), parameters) {}

  int values() const { return static_cast<int>(y_.size()); }
  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& f) {
    model_(p, f, jac_);
    f -= y_;
    return 0;
  }
  int df(const Eigen::VectorXd& p, Eigen::MatrixXd& jac) {
    model_(p, g_, jac);
    return 0;
  }

 private:
  Model model_;
  const Eigen::VectorXd& y_;
  Eigen::VectorXd g_;    ///< values computed alongside a Jacobian, unused
  Eigen::MatrixXd jac_;  ///< Jacobian computed alongside the values, unused
};

}  // namespace tipcast::models::detail
