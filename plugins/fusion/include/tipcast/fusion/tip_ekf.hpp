// The tip-deflection Kalman filter of thesis sections 5.1.2 and 5.2 (eq. 5.8-5.14, state
// of Appendix D.14/D.15), with camera measurements placed at their capture time.
//
// State x = [w, w'] (tip deflection relative to the base, lag positive, and its rate).
// Time update per accelerometer sample, dt apart (eq. 5.13-5.14 with D.14's matrices):
//   x- = A x + B u,   A = [1 dt; 0 1],   B = [dt^2/2; dt]
//   P- = A P A' + Q,  Q = s_a^2 [dt^4/4, dt^3/2; dt^3/2, dt^2]
// u is the tip's acceleration relative to the base, w'' = a_base - a_x (the accelerometer
// reads the tip's absolute acceleration a_base - w''). The filter is linear, so the EKF's
// Jacobians are A and H = [1 0] (section 5.2.2: F = I for the increments, H = 1).
//
// Measurement update (eq. 5.10-5.12) for a deflection z with variance r:
//   K = P- H' / (H P- H' + r),  x = x- + K (z - H x-),  P = (I - K H) P-
// (Joseph form, so P stays symmetric and positive).
//
// Camera frames are ~0.1 s late (sections 4.2.5, 6.3.3). A frame is applied at its
// capture time: the filter keeps its recent history (state, covariance, input and any
// fill of every step), updates the step nearest the capture time and re-runs the steps
// after it. The result is what the filter would have computed had the frame arrived
// without delay (an exact out-of-sequence update for this linear model).
//
// Fills: between camera frames the thesis's EKF types 1-4 feed a stand-in for the missing
// camera data (section 5.2.1). A fill is one deflection value per step; its variance is
// given per step by the caller (the node spreads one camera-like measurement over the
// steps of a camera period, so a fill weighs what a frame would).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>

#include <Eigen/Dense>

#include "tipcast/time.hpp"

namespace tipcast::fusion {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

struct TipEkfParams {
  double accel_noise = 1.2;        ///< s_a, m/s^2: sd of the relative-acceleration input (D.14's 1.2)
  double initial_variance = 1e-4;  ///< m^2 on w at the start (w' gets it per s^2)
  double history = 0.5;            ///< s of steps kept for late camera frames
};

/// Outcome of a camera measurement.
enum class CameraResult { applied, too_old, before_start, duplicate };

class TipEkf {
 public:
  explicit TipEkf(TipEkfParams p = {});

  /// Time update to `t` with relative acceleration u (m/s^2), then the fill (z, variance
  /// r) when r > 0. The first call only sets the time.
  void step(Time t, double u, double fill_z = 0.0, double fill_r = 0.0);
  /// A camera deflection z (m, variance r) captured at `t_capture`.
  CameraResult camera(Time t_capture, double z, double r);

  /// Changes s_a for the steps that follow (replays of late frames use each step's own).
  void set_accel_noise(double s) { params_.accel_noise = s; }

  const Vec2& state() const { return x_; }
  const Mat2& covariance() const { return p_; }
  Time time() const { return t_; }
  bool started() const { return started_; }
  std::size_t history_size() const { return history_.size(); }

  /// One time update, exposed for tests: x, P advanced by dt with input u.
  static void propagate(Vec2& x, Mat2& p, double dt, double u, double accel_noise);
  /// One measurement update of w.
  static void update(Vec2& x, Mat2& p, double z, double r);

 private:
  struct Entry {
    Time t;
    double dt, u, fill_z, fill_r, accel_noise;
    Vec2 x;  ///< posterior after this step (and its fill)
    Mat2 p;
  };
  void trim();

  TipEkfParams params_;
  Vec2 x_ = Vec2::Zero();
  Mat2 p_;
  Time t_ = 0;
  bool started_ = false;
  Time last_camera_t_ = -1;
  std::deque<Entry> history_;
};

}  // namespace tipcast::fusion
