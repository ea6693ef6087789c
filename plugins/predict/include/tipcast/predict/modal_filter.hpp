// The modal estimator-predictor behind predict.modal: one extended Kalman filter over the
// beam's first mode AND the platform that drives it, with the parameters the thesis fixes
// (frequency, damping, forcing gain) and the sensors' own errors (accelerometer bias,
// camera time offset, extra friction) as states, and a prediction that runs the same
// model ahead with the known (or held) motor voltage.
//
// Why this beats the thesis's predictors (sections 5.2-5.3, 6.5): they carry a fused
// deflection ahead with a fixed D.12 beam and the thesis's platform model, whose
// acceleration is wrong at the starts and stops where the vibration is made; their
// accelerometer input carries its bias into the deflection, and the camera is used only as
// "data" 0.1 s old. Here:
//   - the accelerometer is a measurement of the whole tip acceleration (platform plus beam,
//     with its gravity leak through the tip's tilt and a bias state), so the beam's phase is
//     known now, not 0.1 s ago;
//   - camera frames update the state at their capture time (the filter replays the steps
//     since, as fusion.ekf does) with the camera's residual time offset as a state;
//   - the encoder measures the platform's position; the platform's acceleration comes from
//     a first-order motor model with Coulomb friction (static: the dead band, plus a
//     friction state learning what the run adds: cable drag, gear losses);
//   - omega^2, 2 zeta omega and the forcing gain (eq. 3.128's m/M) are states with D.12 and
//     the payload as their prior, learned from the motion;
//   - starts and stops (voltage steps, the platform starting or coming to rest) inflate the
//     platform's uncertainty for `transient` seconds: the backlash and stiction there are
//     what no model holds (section 6.5.2's error spikes);
//   - a halt (issue 19): an encoder miss beyond `encoder_gate` lets the platform's velocity
//     and w' go together (the beam keeps its momentum), and a platform the encoder shows
//     still against its drive is run held, not restarted by the motor model, until it moves
//     or the drive steps.
//
// State x (N = 11):
//   w, w'    tip deflection relative to the platform (m, w > 0: the tip lags) and its rate
//   p, v, a  platform position, velocity and acceleration (m, m/s, m/s^2)
//   f        friction beyond the dead band's (m/s^2, opposes motion)
//   b        accelerometer bias (m/s^2)
//   s        omega^2 (1/s^2)
//   z        2 zeta omega (1/s)
//   g        forcing gain: w'' + z w' + s w = g a
//   d        camera time offset: a frame stamped t_c shows w(t_c + d) (s)
// Dynamics over a step h, the platform's acceleration following the motor model's m with
// the drive's lag tau_a (current rise, gear play):
//   m  = (K u - v) / tau - (c + f) sgn v        (and 0 while stuck: |K u / tau| <= c + f)
//   a += h (m - a) / tau_a;  v += h a;  p += h v + h^2 a / 2;  w' += h (g a - s w - z w');  w += h w'
// (symplectic Euler: energy-preserving for the oscillator, unlike explicit Euler).
// Measurements:
//   accelerometer x, mean over the step:  a - w'' + k_tilt w + b  =  a (1 - g) + (s + k_tilt) w + z w' + b
//   encoder position:                      p
//   camera deflection captured at t_c:     w + (d + t_c - t_step) w'
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Dense>

#include "tipcast/fusion/sensor_fields.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::predict {

/// The platform's first-order motor model: steady speed gain * (|u| - dead_band) sgn u,
/// reached with `time_constant`. Driving backwards (u < 0, or moving backwards) may have its
/// own gain and dead band (gears, cable and friction are not symmetric); 0 = the forward's.
struct PlatformMotorModel {
  double gain = 0.0518;         ///< m/s per volt above the dead band
  double dead_band = 0.535;     ///< V below which the platform does not move (static friction)
  double time_constant = 0.206; ///< s (mechanical)
  double drive_lag = 0.01;      ///< s: how fast the acceleration follows the model (current, gear play)
  double gain_reverse = 0.0;       ///< m/s/V driving backwards; 0 = gain
  double dead_band_reverse = 0.0;  ///< V driving backwards; 0 = dead_band

  /// The gain and dead band for a drive or motion of sign `direction` (< 0: backwards).
  double gain_for(double direction) const { return direction < 0 && gain_reverse > 0 ? gain_reverse : gain; }
  double dead_band_for(double direction) const { return direction < 0 && dead_band_reverse > 0 ? dead_band_reverse : dead_band; }
};

/// The filter's options, with predict.modal's defaults: describe() gives the node's
/// parameter names, ranges, units and texts, so the node and a library user get the same
/// filter. The priors omega and gain are computed by the node (D.12 and the cantilever's
/// tip participation, from the masses) and the rest are not parameters: those are not
/// described. validate(): the drive lag and the history at least a step.
struct ModalFilterParams {
  double step = 2e-3;  ///< s, the filter's step (the accelerometer is averaged over it)
  PlatformMotorModel motor;
  // Priors.
  double omega = 16.07, omega_sd = 0.05;  ///< rad/s; sd relative
  double zeta = 0.0135, zeta_sd = 0.5;    ///< damping ratio; sd relative
  double gain = 1.4, gain_sd = 0.05;      ///< forcing gain; sd absolute
  double tilt_gain = 27.9;                ///< m/s^2 per m of w: gravity leaking through the tip's tilt
  double initial_bias_sd = 0.3;           ///< m/s^2
  double initial_friction_sd = 0.1;       ///< m/s^2
  double delay_sd = 0.005;                ///< s
  // Measurement noise (sd).
  double accel_noise = 0.3;      ///< m/s^2, of a step's mean (sensor noise plus higher modes)
  double encoder_noise = 1e-4;   ///< m
  double encoder_gate = 3.0;      ///< sd: an encoder innovation beyond lets the platform's state, and w' with it, go
                                 ///< (0: never; issue 19, measured on the tuning set only: 3 of 0, 2, 3, 5, 10)
  double camera_noise = 4e-5;    ///< m (issue 19: 2e-5 trusted the camera over the model on beams off D.12)
  // Process noise (sd per sqrt(s)).
  double beam_noise = 0.004;       ///< m/s^2 on w'' (higher modes, softening; issue 19: was 0.01, tuned on rig variants)
  double platform_noise = 0.03;    ///< m/s^2 on the platform acceleration
  double transient_noise = 1.0;    ///< m/s^2 on it during a start or stop
  double friction_walk = 0.02;     ///< m/s^2
  double bias_walk = 0.11;         ///< m/s^2
  double omega_walk = 1e-3;        ///< relative per sqrt(s), on omega^2
  bool acquire_frequency = true;   ///< `acquire_frequency`: re-centre omega on the camera's half periods
  double damping_walk = 1e-3;      ///< 1/s, on 2 zeta omega
  double gain_walk = 1e-3;
  double delay_walk = 1e-4;        ///< s
  fusion::CameraFrameHistory frames;            ///< `history`: s kept for frames that arrive late
  fusion::AccelerometerSaturation saturation;   ///< `accel_limit`: beyond, the reading is saturated and skipped

  static void describe(FieldList<ModalFilterParams>& f) {
    using P = ModalFilterParams;
    using M = PlatformMotorModel;
    f.field(&P::step, "step", "filter step; the accelerometer is averaged over it").unit("s").range(1e-4, 0.02);
    f.field(&P::tilt_gain, "tilt_gain", "gravity leak into the accelerometer's x per metre of deflection (g x tilt / w)")
        .unit("m/s^2/m")
        .range(-1e3, 1e3);
    f.field(&P::motor, &M::gain, "motor_gain", "platform steady speed per volt above the dead band").unit("m/s/V").range(1e-4, 10);
    f.field(&P::motor, &M::dead_band, "dead_band", "voltage the platform's static friction holds").unit("V").range(0, 24);
    f.field(&P::motor, &M::time_constant, "time_constant", "platform mechanical time constant").unit("s").range(1e-3, 10);
    f.field(&P::motor, &M::gain_reverse, "motor_gain_reverse", "platform steady speed per volt driving backwards (0: motor_gain)")
        .unit("m/s/V")
        .range(0, 10);
    f.field(&P::motor, &M::dead_band_reverse, "dead_band_reverse", "dead band driving backwards (0: dead_band)").unit("V").range(0, 24);
    f.field(&P::motor, &M::drive_lag, "drive_lag", "how fast the platform's acceleration follows the motor model").unit("s").range(1e-4, 1);
    f.field(&P::accel_noise, "accel_noise",
            "sd of a step's accelerometer mean (sensor noise, higher modes, walking bias within the step)")
        .unit("m/s^2")
        .range(1e-4, 100);
    f.field(&P::camera_noise, "camera_noise", "sd of a camera deflection (the LED tracker: about 5 um on the rig)").unit("m").range(1e-7, 1);
    f.field(&P::encoder_noise, "encoder_noise", "sd of the encoder position").unit("m").range(1e-7, 1);
    f.field(&P::encoder_gate, "encoder_gate",
            "encoder innovations beyond this many sd, two steps in a row (a halt, a push, a wrong motor constant), widen the platform's position, velocity and acceleration, and w' with the velocity; 0: never")
        .range(0, 1e3);
    f.field(&P::omega_sd, "omega_sd", "prior sd of the frequency, relative to D.12's").range(0, 1);
    f.field(&P::acquire_frequency, "acquire_frequency",
            "re-centre the frequency on the camera's measured half periods when they put it outside the prior (a rig whose first mode is not D.12's)");
    f.field(&P::gain_sd, "gain_sd", "prior sd of the forcing gain (the cantilever prior is within a few per cent)").range(0, 10);
    f.field(&P::beam_noise, "beam_noise", "process noise on w'' (higher modes, softening)").unit("m/s^2/sqrt(s)").range(0, 100);
    f.field(&P::platform_noise, "platform_noise", "process noise on the platform acceleration").unit("m/s^2/sqrt(s)").range(0, 100);
    f.field(&P::transient_noise, "transient_noise", "platform process noise during a start or stop").unit("m/s^2/sqrt(s)").range(0, 1000);
    f.field(&P::bias_walk, "bias_walk",
            "random walk of the accelerometer bias (the MMA7260Q's walking bias: 0.05 m/s^2 over 0.4 s)")
        .unit("m/s^2/sqrt(s)")
        .range(0, 100);
    f.fields_of(&P::frames);
    f.fields_of(&P::saturation);
  }

  /// The rules across fields: the drive lag and the history cover at least one step.
  std::optional<FieldProblem> validate() const;
};

/// The first mode's tip participation: how much tip deflection a unit platform acceleration
/// forces, relative to the stiffness (w'' + 2 zeta omega w' + omega^2 w = g a). Mode shape
/// phi = cosh bx - cos bx - sigma (sinh bx - sin bx), sigma from phi''(L) = 0, bL the root of
/// the frequency equation with the tip mass.
double cantilever_tip_participation(double beam_mass, double tip_mass);

/// The voltage over time, for the motor model (a schedule known in advance, or the
/// measured voltage held).
using VoltageAt = std::function<double(double)>;

enum class FrameResult { applied, duplicate, too_old };

class ModalFilter {
 public:
  static constexpr int N = 11;
  enum Index : int { W = 0, WD, PX, V, A, F, B, S, Z, G, D };
  using State = Eigen::Matrix<double, N, 1>;
  using Cov = Eigen::Matrix<double, N, N>;

  explicit ModalFilter(const ModalFilterParams& p);

  /// One step to time `t_end` (= previous + step) with the motor voltage over it, the mean
  /// of the accelerometer's x over it (nullopt: none or saturated), the latest encoder
  /// position. The first call starts the filter at t_end - step with p = encoder.
  void step(double t_end, double voltage, const double* accel_mean, const double* encoder);
  /// A camera deflection captured at t_capture (at most `history` old, not in the future).
  FrameResult camera(double t_capture, double deflection);
  /// Mark a start or stop: the platform's process noise is `transient_noise` until `until`.
  void transient_until(double until) { transient_until_ = until; }
  /// Mark a step of the drive at t (a start, a stop, a new level): a platform held against
  /// the old drive is given the motor's time constant to move under the new one.
  void drive_changed(double t) {
    hold_.demand_since = t;
    hold_.held = false;
  }

  /// w at t() + horizon, running the model ahead with `voltage`; its variance in *variance.
  /// A platform held against its drive stays held until `voltage` changes over the horizon.
  double predict(double horizon, const VoltageAt& voltage, double* variance) const;

  bool started() const { return !history_.empty(); }
  double time() const { return history_.empty() ? 0.0 : history_.back().t; }
  const State& state() const { return history_.back().x; }
  const Cov& covariance() const { return history_.back().P; }
  std::uint64_t rejected_accel() const { return rejected_accel_; }

 private:
  struct Frame {
    double t_capture, value;
  };
  /// What a step took in and what it left: enough to redo it after a late frame.
  struct Entry {
    double t = 0.0, voltage = 0.0, accel = 0.0, encoder = 0.0;
    bool has_accel = false, has_encoder = false;
    std::vector<Frame> frames;
    double reseed_omega = 0.0;  ///< > 0: the frequency acquisition re-centres omega here (rad/s)
    bool held = false;          ///< the platform is held against its drive over this step (held_against_drive)
    bool encoder_missed = false;  ///< the encoder missed the model beyond encoder_gate at this step (run_step's result)
    State x;
    Cov P;
  };
  /// The motor model's acceleration; its derivatives by v and f when asked.
  double motor(const State& x, double u, double* da_dv, double* da_df) const;
  /// The Coulomb friction (dead band plus the friction state) for a drive or motion of
  /// sign `direction`, m/s^2.
  double friction(const State& x, double direction) const;
  /// True when the drive of voltage u cannot overcome the friction from rest.
  bool holds_at_rest(const State& x, double u) const;
  /// The mean over one step with voltage u (`held`: the platform held still whatever the
  /// drive); the motor model's derivatives by v and f.
  void advance_mean(State& x, double u, bool held, double* dm_dv, double* dm_df) const;
  /// Whether the step to t_end finds the platform held against its drive (see step()).
  bool held_against_drive(double t_end, double voltage, const double* encoder);
  /// Advances (x, P) over one step into e.x, e.P and applies e's measurements;
  /// `missed_before`: the step before missed the encoder beyond its gate.
  void run_step(const State& x, const Cov& P, bool missed_before, Entry& e) const;
  /// The frequency re-centred to omega (and the damping with it), its covariance the prior's.
  void reseed(State& x, Cov& P, double omega) const;
  void update(State& x, Cov& P, const Eigen::Matrix<double, 1, N>& H, double innovation, double r) const;

  ModalFilterParams p_;
  double h_;
  std::deque<Entry> history_;
  double transient_until_ = -1.0;
  /// Frequency acquisition: the camera's crossings of the model's quasi-static deflection
  /// g a / omega^2 give half periods; three that agree and put omega outside its prior
  /// re-centre it (the prior is D.12's, a rig's first mode may be 1.5 to 4 Hz).
  struct Acquisition {
    bool has_last = false;
    double last_t = 0.0, last_r = 0.0, last_cross = -1.0, peak = 0.0;
    std::deque<double> half_periods;
  } acquisition_;
  /// Takes a frame (in capture order) into the acquisition; returns omega to re-centre to, or 0.
  double acquire(double t_capture, double deflection);
  /// The hold watch (held_against_drive): the encoder position the last motion was measured
  /// at, when, its direction and the interval before it; the direction the drive demands
  /// (0: none, it cannot beat the friction) and since when (or since its last step).
  struct HoldWatch {
    bool has_position = false, held = false;
    double position = 0.0, moved_t = 0.0, interval = 0.0, demand_since = -1.0;
    double moved_direction = 0.0, demand_direction = 0.0;
  } hold_;
  mutable std::uint64_t rejected_accel_ = 0;
};

}  // namespace tipcast::predict
