// The tip-deflection Kalman filter of thesis sections 5.1.2 and 5.2 (eq. 5.8-5.14, state
// of Appendix D.14/D.15), with camera measurements placed at their capture time.
//
// State x = [w, w', b]: tip deflection relative to the base (lag positive), its rate, and
// the accelerometer's bias b (an addition to the thesis's two states; with `bias_walk` and
// `initial_bias` zero, the default, b stays 0 with no variance and the filter is exactly
// the thesis's). A bias state lets the camera remove the cross-axis gravity and walking
// bias the accelerometer integrates over the camera's 0.1 s lag.
// Time update per accelerometer sample, dt apart (eq. 5.13-5.14 with D.14's matrices):
//   x- = A x + B u,   A = [1 dt dt^2/2; 0 1 dt; 0 0 1],   B = [dt^2/2; dt; 0]
//   P- = A P A' + Q,  Q = s_a^2 [dt^4/4, dt^3/2; dt^3/2, dt^2] (w, w') + s_b^2 dt (b)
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
// Without an accelerometer (issue 19): a step may instead be driven by the beam's own
// dynamics (eq. 3.128 per unit modal mass, BeamModel), the input u then being the
// platform's acceleration a (modelled or from the encoder):
//   w'' = kappa a - omega^2 w - 2 zeta omega w'
// advanced exactly over dt (zero-order hold of a), P by the same transition and the
// double integrator's Q with s_a the model's noise. Camera replays redo such a step the
// same way. The bias state, if any, is left as it is (nothing measures it).
//
// Fills: between camera frames the thesis's EKF types 1-4 feed a stand-in for the missing
// camera data (section 5.2.1). A fill is one deflection value per step; its variance is
// given per step by the caller (the node spreads one camera-like measurement over the
// steps of a camera period, so a fill weighs what a frame would).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include <Eigen/Dense>

#include "tipcast/fusion/sensor_fields.hpp"
#include "tipcast/sdk/params.hpp"
#include "tipcast/time.hpp"

namespace tipcast::fusion {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

/// The filter's options; describe() gives them fusion.ekf's parameter names, ranges and
/// texts (accel_noise may change while a run goes on: TipEkf::set_accel_noise).
struct TipEkfParams {
  double accel_noise = 1.2;        ///< s_a, m/s^2: sd of the relative-acceleration input (D.14's 1.2)
  double initial_variance = 1e-4;  ///< m^2 on w at the start (w' gets it per s^2)
  CameraFrameHistory frames;       ///< s of steps kept for late camera frames (`history`)
  double bias_walk = 0.0;          ///< s_b, m/s^2 per sqrt(s): random walk of the bias (0: no bias state)
  double initial_bias = 0.0;       ///< m/s^2, sd of the bias at the start

  static void describe(FieldList<TipEkfParams>& f) {
    f.field(&TipEkfParams::accel_noise, "accel_noise", "sd of the relative-acceleration input (process noise; D.14: 1.2)")
        .unit("m/s^2")
        .range(1e-6, 1e3)
        .runtime();
    f.fields_of(&TipEkfParams::frames);
    f.field(&TipEkfParams::initial_variance, "initial_variance", "variance of w (and w') at the start").unit("m^2").range(1e-12, 1);
    f.field(&TipEkfParams::bias_walk, "bias_walk", "random walk of an accelerometer-bias state (0: the thesis's two states)")
        .unit("m/s^2/sqrt(s)")
        .range(0, 100);
    f.field(&TipEkfParams::initial_bias, "initial_bias", "sd of the accelerometer bias at the start (with bias_walk)")
        .unit("m/s^2")
        .range(0, 100);
  }
};

/// The beam's dynamics for a step with no accelerometer reading: w'' = kappa a - omega^2 w
/// - 2 zeta omega w'. omega 0 (the default): none, u is the measured relative acceleration.
struct BeamModel {
  double omega = 0.0;  ///< rad/s
  double zeta = 0.0;   ///< damping ratio
  double kappa = 1.0;  ///< forcing per unit platform acceleration (eq. 3.128: m / M)
  bool active() const { return omega > 0.0; }
};

/// Outcome of a camera measurement.
enum class CameraResult { applied, too_old, before_start, duplicate };

class TipEkf {
 public:
  explicit TipEkf(TipEkfParams p = {});

  /// Time update to `t` with relative acceleration u (m/s^2), then the fill (z, variance
  /// r) when r > 0. The first call only sets the time. With an active `beam`, u is the
  /// platform's acceleration and the beam's dynamics advance the state (no accelerometer).
  void step(Time t, double u, double fill_z = 0.0, double fill_r = 0.0, const BeamModel& beam = {});
  /// A camera deflection z (m, variance r) captured at `t_capture`.
  CameraResult camera(Time t_capture, double z, double r);

  /// Changes s_a for the steps that follow (replays of late frames use each step's own).
  void set_accel_noise(double s) { params_.accel_noise = s; }

  Vec2 state() const { return x_.head<2>(); }
  Mat2 covariance() const { return p_.topLeftCorner<2, 2>(); }
  double bias() const { return x_(2); }
  Time time() const { return t_; }
  bool started() const { return started_; }
  std::size_t history_size() const { return history_.size(); }

  /// One time update: x, P advanced by dt with input u.
  static void propagate(Vec3& x, Mat3& p, double dt, double u, double accel_noise, double bias_walk);
  /// One measurement update of w.
  static void update(Vec3& x, Mat3& p, double z, double r);
  /// One time update by the beam's dynamics: x, P advanced by dt with platform acceleration a.
  static void propagate_beam(Vec3& x, Mat3& p, double dt, double a, double noise, double bias_walk, const BeamModel& beam);

 private:
  struct Frame {
    Time t_capture;
    double z, r;
  };
  struct Entry {
    Time t;
    double dt, u, fill_z, fill_r, accel_noise;
    BeamModel beam;             ///< active: a step with no accelerometer reading (u = a)
    std::vector<Frame> frames;  ///< camera frames applied at this step (kept for replays)
    Vec3 x;  ///< posterior after this step (and its fill)
    Mat3 p;
  };
  void trim();

  TipEkfParams params_;
  Vec3 x_ = Vec3::Zero();
  Mat3 p_;
  Time t_ = 0;
  bool started_ = false;
  std::deque<Entry> history_;
};

}  // namespace tipcast::fusion
