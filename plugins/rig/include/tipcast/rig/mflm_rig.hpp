// The simulated mobile flexible-link manipulator: truth dynamics of the test rig.
//
// Generalized coordinates, all referred to the gearbox output shaft:
//   i            armature current, A           L i' = V - R i - k_e w_m
//   th_m, w_m    motor side of the gear         J_r N^2 w_m' = k_i i r(th_m) - T_g - v w_m - T_c tanh(w_m / w_e)
//   th_w, w_w    wheel (x = R_w th_w, no slip)  (J_w + m R_w^2) w_w' + R_w P' q'' = T_g - T_roll - R_w F_cable + R_w F_push
//   q, q'        beam modal coordinates         R_w P w_w' + M q'' = -C q' - dV/dq
// r(th_m) = 1 + a cos(n N th_m) is the torque ripple (1 by default, RigParams::torque_ripple).
// Gear torque through the backlash: T_g = k_g dz(th_m - th_w) + c_g (w_m - w_w) in
// contact, 0 inside the play. Rolling resistance is stick-slip: while the wheel is stuck
// (w_w = 0) it holds whatever torque up to the breakaway torque mu_s m g R_w (plus the
// cable's drag); moving, it is sign(w_w) (T_c + (T_s - T_c) exp(-(v / v_s)^2)) + c w_w.
// A halt holds the wheel still whatever the torque (section 6.2.4).
//
// Fixed-step RK4 (default 100 us, under a quarter of the electrical time constant; 50 us
// changed nothing a sensor can see and cost twice as much); the input
// voltage and a push force are held over each step at their mid-step values, stick/slip
// transitions are decided between steps. Step k ends at exactly k * step nanoseconds.
#pragma once

#include <array>
#include <functional>
#include <vector>

#include "tipcast/models/voltage_schedule.hpp"
#include "tipcast/rig/beam_modes.hpp"
#include "tipcast/rig/rig_params.hpp"
#include "tipcast/time.hpp"

namespace tipcast::rig {

/// A scripted disturbance.
struct Disturbance {
  enum class Kind { halt, push, payload };  // jerks are a train of pushes (rig.mflm expands them)
  Kind kind = Kind::halt;
  double t = 0.0;         ///< s, when it starts
  double duration = 0.0;  ///< s (halt: how long the platform is held; push: pulse length)
  double value = 0.0;     ///< push: impulse, N s (positive forward); payload: new payload, kg
};

/// The input voltage as a function of time (s).
using VoltageFunction = std::function<double(double)>;

/// Step input: `voltage` from `start` for `duration` (negative duration: for ever).
VoltageFunction step_voltage(double voltage, double start, double duration);
/// Scripted profile: (t, V) points; before the first point 0 V; `linear` interpolates,
/// otherwise each value holds until the next point. The schedule's (the predictors know it too).
using models::profile_voltage;

/// The instantaneous truth of the rig.
struct RigTruth {
  double tip_w = 0.0, tip_w_dot = 0.0, tip_w_ddot = 0.0;  ///< w > 0: tip lags (a > 0 makes w > 0)
  double base_d = 0.0, base_v = 0.0, base_a = 0.0;
  double tip_tilt = 0.0;     ///< rad, the tip's slope du/ds from vertical, towards the direction of travel
  double wheel_angle = 0.0;  ///< rad
  double motor_angle = 0.0;  ///< rad at the output shaft
  double current = 0.0;      ///< A
  double voltage = 0.0;      ///< V
  bool stuck = false;        ///< wheel stuck by static friction or held by a halt
};

class MflmRig {
 public:
  static constexpr int kFixed = 5;  // i, th_m, w_m, th_w, w_w
  static constexpr int kStateSize = kFixed + 2 * kMaxModes;
  using State = std::array<double, kStateSize>;

  MflmRig(const RigParams& params, VoltageFunction voltage, std::vector<Disturbance> disturbances = {});

  /// Integrates until the current time is at or past `t` (ns).
  void advance_to(Time t);
  /// The truth at time t (ns), between the last two steps (linear interpolation of the
  /// state; accelerations evaluated there). Requires t within the last step: call
  /// advance_to(t) first.
  RigTruth sample(Time t) const;
  /// Starts the beam from rest at a tip deflection w (m, lag positive) in its first mode.
  void set_tip_deflection(double w);
  /// Holds the platform for ever (bench rig use: a clamped base).
  void hold_base(bool held) { held_forever_ = held; }

  Time now() const { return t_; }
  Time step_ns() const { return h_ns_; }
  const RigParams& params() const { return p_; }
  const BeamModel& beam() const { return beam_; }
  const State& state() const { return x_; }

 private:
  struct Forces {
    double v_in = 0.0, push = 0.0;
    bool stuck = false;
  };
  void derivative(const State& x, const Forces& f, State& dx, double* base_acc = nullptr, ModeVector* qdd = nullptr) const;
  double gear_torque(const State& x) const;
  double holding_torque(const State& x, double push) const;
  double push_force(double t) const;
  bool halted(double t) const;
  void rebuild();
  void step();

  RigParams p_;
  VoltageFunction voltage_;
  std::vector<Disturbance> halts_, pushes_, payloads_;
  std::size_t next_payload_ = 0;
  BeamModel beam_;
  double ei_scale_ = 0.0;  ///< EI scale first_mode_frequency gave at the start, kept on a payload change (0: recalibrate)
  // Mass matrix (1 + n) of the moving platform and its inverse; the beam's alone.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxModes + 1, kMaxModes + 1> minv_full_;
  ModeMatrix minv_beam_;
  double j_motor_ = 0.0, j_wheel_ = 0.0, mass_ = 0.0;
  double t_static_ = 0.0, t_coulomb_ = 0.0;
  Time h_ns_ = 50'000;
  double h_ = 50e-6;
  Time t_ = 0;
  State x_{}, x_prev_{};
  bool stuck_ = true, step_stuck_ = true;
  bool held_forever_ = false;
  double dir_ = 1.0;  ///< direction the wheel last moved or was pushed towards
};

}  // namespace tipcast::rig
