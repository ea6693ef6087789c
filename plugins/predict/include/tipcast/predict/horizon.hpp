// j-step-ahead prediction of the tip (thesis section 5.3, eq. 5.23-5.29), computed without
// re-simulating the run at every sample.
//
// The beam on the platform (eq. 3.128 with D.12's frequency and damping):
//   w'' + 2 zeta w_n w' + w_n^2 w = kappa a(t),   x = [w, w']
// discretised on a grid of step T (zero-order hold of the platform acceleration a):
//   x(k+1) = Phi x(k) + Gamma a(k)                                              (eq. 5.23)
//   x(k+j) = Phi^j x(k) + sum_{n=1..j} Phi^(n-1) Gamma a(k+j-n)                 (eq. 5.28)
// The sum, S(k), is the forced response over the horizon. It slides with k:
//   S(k+1) = Phi S(k) + Gamma a(k+j) - Phi^j Gamma a(k)
// so each grid step costs O(1) instead of O(j); the recursion is re-seeded from the naive
// sum every `reseed` steps so rounding cannot accumulate (a test checks it against the
// naive sum). The future a comes from the thesis's platform model (eq. 3.48 / 5.29) run
// ahead with the known input voltage schedule (ModelLookahead).
#pragma once

#include <cstddef>
#include <deque>
#include <functional>

#include <Eigen/Dense>

#include "tipcast/models/mflm_model.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::predict {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

/// The prediction horizon's description, the same in every predictor (predict.*): how far
/// ahead, s, settable while a run goes on. The default is the member's initialiser
/// (kDefaultHorizon, the thesis's 0.15 s).
inline constexpr double kDefaultHorizon = 0.15;  ///< s
template <class S>
ParamBuilder describe_horizon(FieldList<S>& f, double S::*member) {
  return f.field(member, "horizon", "how far ahead to predict (the thesis's predict-ahead point, section 5.9)")
      .unit("s")
      .range(0.001, 2.0)
      .runtime();
}

/// The beam's horizon. The predictors' `horizon` and `grid` parameters are its fields
/// (describe()); omega, zeta and kappa they compute from the payload (not parameters).
struct BeamHorizonParams {
  double omega = 16.07;   ///< w_n, rad/s
  double zeta = 0.0135;   ///< damping ratio (D.12)
  double kappa = 1.0;     ///< forcing per unit platform acceleration (eq. 3.128: m / M)
  double grid = 1e-3;     ///< T, s
  double horizon = kDefaultHorizon;  ///< s (rounded to whole grid steps)

  static void describe(FieldList<BeamHorizonParams>& f) {
    describe_horizon(f, &BeamHorizonParams::horizon);
    f.field(&BeamHorizonParams::grid, "grid", "step of the model and of the horizon sum").unit("s").range(1e-5, 0.05);
  }
};

class BeamHorizon {
 public:
  explicit BeamHorizon(const BeamHorizonParams& p);
  /// Phi for an arbitrary time span (the estimate's own time to the horizon).
  Mat2 transition(double seconds) const;
  const Mat2& phi() const { return phi_; }
  const Vec2& gamma() const { return gamma_; }
  std::size_t steps() const { return j_; }
  double horizon() const { return static_cast<double>(j_) * p_.grid; }

  /// Naive eq. 5.28 forcing sum over a window of j accelerations a(k) .. a(k+j-1).
  Vec2 naive_forcing(const std::deque<double>& window) const;
  /// Sets the window (j accelerations from grid point k on) and S(k) by the naive sum.
  void reset(std::deque<double> window);
  /// Slides the window one step: drops a(k), appends a(k+j); S by the recursion.
  void advance(double a_next);
  const std::deque<double>& window() const { return window_; }
  const Vec2& forcing() const { return s_; }

 private:
  BeamHorizonParams p_;
  Mat2 a_c_, phi_, phi_j_;
  Vec2 b_c_, gamma_, phi_j_gamma_;
  std::size_t j_ = 1;
  Vec2 s_ = Vec2::Zero();
  std::deque<double> window_;
  std::size_t since_seed_ = 0;
  static constexpr std::size_t kReseed = 4096;
};

/// The thesis's MFLM model run ahead on a fixed grid with the voltage schedule known in
/// advance (as the thesis's predictor knows Vin and the run length, Appendix D.16): the
/// platform acceleration and the modelled deflection at each grid point.
class ModelLookahead {
 public:
  using Schedule = std::function<double(double)>;  ///< voltage at time t (s)
  ModelLookahead(const models::MflmParams& p, Schedule voltage, double grid);
  /// Grid point k (time k * grid), computed on demand; k must not decrease below the
  /// oldest kept point (forget() drops the ones before).
  double acceleration(std::size_t k);
  double deflection(std::size_t k);
  void forget_before(std::size_t k);
  /// From grid point k on, the voltage is `v` for ever (a measured input held: what a
  /// predictor fed the live voltage assumes); points already computed after k are redone.
  void hold_voltage(std::size_t k, double v);
  /// The measured `v` over the grid step after point k, then the `planned` schedule (a drive
  /// known in advance followed from the live voltage); points after k are redone.
  void hold_voltage_then(std::size_t k, double v, const Schedule& planned);

 private:
  void extend_to(std::size_t k);
  void redo_after(std::size_t k);  ///< drops the points computed after k (the voltage changed)
  models::MflmModel model_;
  Schedule voltage_;
  double grid_;
  std::size_t first_ = 0;
  std::deque<double> accel_, deflection_;
  std::deque<models::MflmState> states_;
};


}  // namespace tipcast::predict
