#include "tipcast/predict/modal_filter.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "tipcast/models/beam.hpp"

namespace tipcast::predict {

namespace {
using Row = Eigen::Matrix<double, 1, ModalFilter::N>;
constexpr double kMoving = 1e-4;  // m/s: below, the platform counts as at rest (stiction)
constexpr double kSlipTime = 0.02;     // s: an encoder miss beyond the gate is taken to have built up over this
constexpr double kAcquirePeak = 3e-4;  // m: a half period counts for the acquisition when it swings this far
constexpr double kHeldAfter = 0.01;    // s: least stillness of a moving platform taken as held (encoder ticks jitter)

double sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }
}  // namespace

double cantilever_tip_participation(double beam_mass, double tip_mass) {
  const double bl = models::cantilever_roots(1, tip_mass / beam_mass).front();
  const double sigma = (std::cosh(bl) + std::cos(bl)) / (std::sinh(bl) + std::sin(bl));
  auto phi = [&](double x) { return std::cosh(x) - std::cos(x) - sigma * (std::sinh(x) - std::sin(x)); };
  const int n = 400;  // Simpson over x = b s in [0, bL]
  double i1 = 0.0, i2 = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double x = bl * k / n, wgt = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    i1 += wgt * phi(x);
    i2 += wgt * phi(x) * phi(x);
  }
  i1 *= 1.0 / (3.0 * n);  // mean over the length
  i2 *= 1.0 / (3.0 * n);
  const double tip = phi(bl);
  return tip * (beam_mass * i1 + tip_mass * tip) / (beam_mass * i2 + tip_mass * tip * tip);
}

std::optional<FieldProblem> ModalFilterParams::validate() const {
  std::ostringstream step_text;
  step_text << step;
  if (!(motor.drive_lag >= step))
    return FieldProblem{"drive_lag", "must be at least a filter step (step " + step_text.str() + " s): the acceleration follows the model over steps"};
  if (!(frames.history > step))
    return FieldProblem{"history", "must be longer than a filter step (step " + step_text.str() + " s): a late frame needs a step to land in"};
  return std::nullopt;
}

ModalFilter::ModalFilter(const ModalFilterParams& p) : p_(p), h_(p.step) { require_valid_fields(p_); }

double ModalFilter::friction(const State& x, double direction) const {
  return std::max(0.0, p_.motor.gain_for(direction) * p_.motor.dead_band_for(direction) / p_.motor.time_constant + x(F));
}

bool ModalFilter::holds_at_rest(const State& x, double u) const {
  return std::abs(p_.motor.gain_for(u) * u / p_.motor.time_constant) <= friction(x, u);
}

double ModalFilter::motor(const State& x, double u, double* da_dv, double* da_df) const {
  const double tau = p_.motor.time_constant;
  const double v = x(V);
  const double drive = p_.motor.gain_for(u) * u / tau;     // the gain of the voltage's way
  const double direction = std::abs(v) < kMoving ? u : v;  // friction: at rest the drive's way, else the motion's
  const double friction = this->friction(x, direction);
  if (da_dv) *da_dv = 0.0;
  if (da_df) *da_df = 0.0;
  if (std::abs(v) < kMoving) {  // at rest: breaks away only when the drive beats the friction
    if (holds_at_rest(x, u)) return 0.0;
    if (da_df) *da_df = -sign(drive);
    return drive - friction * sign(drive);
  }
  if (da_dv) *da_dv = -1.0 / tau;
  if (da_df) *da_df = -sign(v);
  return drive - v / tau - friction * sign(v);
}

void ModalFilter::update(State& x, Cov& P, const Row& H, double innovation, double r) const {
  const Eigen::Matrix<double, N, 1> PHt = P * H.transpose();
  const double s = H.dot(PHt) + r;
  if (!(s > 0)) return;
  const Eigen::Matrix<double, N, 1> K = PHt / s;
  x += K * innovation;
  P -= K * PHt.transpose();
}

void ModalFilter::advance_mean(State& x, double u, bool held, double* dm_dv, double* dm_df) const {
  const double h = h_, k = h_ / p_.motor.drive_lag;
  double m = 0.0;
  if (held) {
    if (dm_dv) *dm_dv = 0.0;
    if (dm_df) *dm_df = 0.0;
  } else {
    m = motor(x, u, dm_dv, dm_df);
  }
  const State x0 = x;
  x(A) = x0(A) + k * (m - x0(A));
  x(V) = x0(V) + h * x0(A);
  if ((held || holds_at_rest(x0, u)) && (std::abs(x0(V)) < kMoving || sign(x(V)) != sign(x0(V)))) {
    x(V) = 0.0;  // stuck, or came to rest within the step: static friction holds it
    x(A) = (1.0 - k) * x0(A) * (std::abs(x0(V)) < kMoving ? 1.0 : 0.0);
  }
  x(PX) = x0(PX) + h * x0(V) + 0.5 * h * h * x0(A);
  const double wdd = x0(G) * x0(A) - x0(S) * x0(W) - x0(Z) * x0(WD);
  x(WD) = x0(WD) + h * wdd;
  x(W) = x0(W) + h * x(WD);
}

void ModalFilter::reseed(State& x, Cov& P, double omega) const {
  const double old = std::sqrt(x(S));
  x(S) = omega * omega;
  x(Z) *= omega / old;
  // The camera's offset goes back to its prior with them: while the wrong frequency ran, it
  // took up part of the phase that frequency lost. (Keeping its value with the variance
  // widened by its square, as the beam's state below, left the phase wrong: tuning-07 0.611
  // against 0.481.)
  for (const int i : {static_cast<int>(S), static_cast<int>(Z), static_cast<int>(D)}) {
    P.row(i).setZero();
    P.col(i).setZero();
  }
  P(S, S) = std::pow(2.0 * p_.omega_sd * x(S), 2);
  P(Z, Z) = std::pow(p_.zeta_sd * x(Z), 2);
  P(D, D) = p_.delay_sd * p_.delay_sd;
  x(D) = 0.0;
  // The beam's state was tracked with the wrong frequency: let the data place it again.
  P(W, W) += std::pow(x(W), 2);
  P(WD, WD) += std::pow(x(WD), 2);
}

void ModalFilter::run_step(const State& x_in, const Cov& P_in, bool missed_before, Entry& e) const {
  const double h = h_, k = h_ / p_.motor.drive_lag;
  double dm_dv = 0.0, dm_df = 0.0;
  State x0 = x_in;
  Cov P0 = P_in;
  if (e.reseed_omega > 0) reseed(x0, P0, e.reseed_omega);
  State x = x0;
  advance_mean(x, e.voltage, e.held, &dm_dv, &dm_df);

  // Jacobian of the step.
  Cov Fm = Cov::Identity();
  Fm(A, A) = 1.0 - k;
  Fm(A, V) = k * dm_dv;
  Fm(A, F) = k * dm_df;
  Fm(V, A) = h;
  Fm(PX, V) = h;
  Fm(PX, A) = 0.5 * h * h;
  Row dwd = Row::Zero();
  dwd(W) = -h * x0(S);
  dwd(WD) = 1.0 - h * x0(Z);
  dwd(S) = -h * x0(W);
  dwd(Z) = -h * x0(WD);
  dwd(G) = h * x0(A);
  dwd(A) = h * x0(G);
  Fm.row(WD) = dwd;
  Fm.row(W) = Row::Unit(W) + h * dwd;

  // F P F' with F the identity but for the rows of w, w', p, v, a: 5 rows then 5 columns
  // instead of two dense 11x11 products.
  static constexpr int kMoved[] = {W, WD, PX, V, A};
  Cov M = P0;
  for (const int r : kMoved) M.row(r).noalias() = Fm.row(r) * P0;
  Cov P = M;
  for (const int c : kMoved) P.col(c).noalias() = M * Fm.row(c).transpose();
  // Process noise: forces on the beam enter w'' (and w through the symplectic step), the
  // platform's unmodelled forces its acceleration; the rest walk.
  const double qb = p_.beam_noise * p_.beam_noise * h;
  P(WD, WD) += qb;
  P(W, W) += h * h * qb;
  P(W, WD) += h * qb;
  P(WD, W) += h * qb;
  const double plat = e.t <= transient_until_ ? p_.transient_noise : p_.platform_noise;
  P(A, A) += plat * plat * h;
  P(F, F) += p_.friction_walk * p_.friction_walk * h;
  P(B, B) += p_.bias_walk * p_.bias_walk * h;
  const double s_walk = p_.omega_walk * x0(S);
  P(S, S) += s_walk * s_walk * h;
  P(Z, Z) += p_.damping_walk * p_.damping_walk * h;
  P(G, G) += p_.gain_walk * p_.gain_walk * h;
  P(D, D) += p_.delay_walk * p_.delay_walk * h;

  // The accelerometer's mean over the step, taken at the step's end.
  if (e.has_accel) {
    const double a1 = x(A);
    const double predicted = a1 * (1.0 - x(G)) + (x(S) + p_.tilt_gain) * x(W) + x(Z) * x(WD) + x(B);
    Row H = Row::Zero();
    H(W) = x(S) + p_.tilt_gain;
    H(WD) = x(Z);
    H(B) = 1.0;
    H(S) = x(W);
    H(Z) = x(WD);
    H(G) = -a1;
    H(A) = 1.0 - x(G);
    update(x, P, H, e.accel - predicted, p_.accel_noise * p_.accel_noise);
  }
  if (e.has_encoder) {
    const double r = e.encoder - x(PX), rr = p_.encoder_noise * p_.encoder_noise;
    e.encoder_missed = p_.encoder_gate > 0 && r * r > p_.encoder_gate * p_.encoder_gate * (P(PX, PX) + rr);
    if (e.encoder_missed && missed_before) {
      // The platform moved as no model holds (a halt, a push, a slip, a wrong motor
      // constant): its position, velocity and acceleration are let go by what the miss
      // implies over kSlipTime, and the encoder finds them again over the next steps. Two
      // misses in a row, not one: an encoder with noise of its sd misses 3 sd by chance a
      // few times a second, and each let-go also loosens w' (below).
      // An impulse on the platform changes its velocity at once and the beam keeps its
      // momentum: w' moves by g times the velocity's change (eq. 3.128 integrated over the
      // impulse), so v and w' are let go together.
      const double dv = r / kSlipTime, da = dv / kSlipTime, g = x(G);
      P(PX, PX) += r * r;
      P(V, V) += dv * dv;
      P(V, WD) += g * dv * dv;
      P(WD, V) += g * dv * dv;
      P(WD, WD) += g * g * dv * dv;
      P(A, A) += da * da;
    }
    update(x, P, Row::Unit(PX), r, rr);
  }
  for (const Frame& f : e.frames) {
    const double offset = x(D) + (f.t_capture - e.t);
    Row H = Row::Zero();
    H(W) = 1.0;
    H(WD) = offset;
    H(D) = x(WD);
    update(x, P, H, f.value - (x(W) + offset * x(WD)), p_.camera_noise * p_.camera_noise);
  }
  P = 0.5 * (P + P.transpose());
  if (x(S) < 1e-3) x(S) = 1e-3;  // omega^2 stays positive whatever a bad stretch of data says
  if (x(Z) < 0.0) x(Z) = 0.0;
  e.x = x;
  e.P = P;
}

void ModalFilter::step(double t_end, double voltage, const double* accel_mean, const double* encoder) {
  Entry e;
  e.t = t_end;
  e.voltage = voltage;
  if (accel_mean && std::abs(*accel_mean) <= p_.saturation.accel_limit) {
    e.has_accel = true;
    e.accel = *accel_mean;
  } else if (accel_mean) {
    ++rejected_accel_;
  }
  if (encoder) {
    e.has_encoder = true;
    e.encoder = *encoder;
  }
  e.held = held_against_drive(t_end, voltage, encoder);
  if (history_.empty()) {
    State x = State::Zero();
    x(PX) = encoder ? *encoder : 0.0;
    x(S) = p_.omega * p_.omega;
    x(Z) = 2.0 * p_.zeta * p_.omega;
    x(G) = p_.gain;
    Cov P = Cov::Zero();
    P(W, W) = 1e-6;
    P(WD, WD) = 1e-4;
    P(PX, PX) = p_.encoder_noise * p_.encoder_noise;
    P(V, V) = 1e-6;
    P(A, A) = 1e-4;
    P(F, F) = p_.initial_friction_sd * p_.initial_friction_sd;
    P(B, B) = p_.initial_bias_sd * p_.initial_bias_sd;
    const double ds = 2.0 * p_.omega_sd * x(S);
    P(S, S) = ds * ds;
    P(Z, Z) = std::pow(p_.zeta_sd * x(Z), 2);
    P(G, G) = p_.gain_sd * p_.gain_sd;
    P(D, D) = p_.delay_sd * p_.delay_sd;
    run_step(x, P, false, e);
  } else {
    run_step(history_.back().x, history_.back().P, history_.back().encoder_missed, e);
  }
  history_.push_back(std::move(e));
  while (history_.size() > 2 && history_.front().t < t_end - p_.frames.history) history_.pop_front();
}

bool ModalFilter::held_against_drive(double t_end, double voltage, const double* encoder) {
  // A halt (a hand, an obstacle, a wheel caught): the drive demands motion and the encoder
  // shows none. The motor model would otherwise start the platform again at every step and
  // over every horizon, foreseeing a start that does not come. Held:
  //   - a platform moving the drive's way: when the encoder stops for 5 of its intervals
  //     between two motions under this drive (at least kHeldAfter), far longer than its
  //     ticks at that speed;
  //   - otherwise (a start, a reversal, where the gear play is crossed first, or a single
  //     tick): after the motor's time constant since the drive began or the encoder last
  //     moved, in which a free platform reaches most of its speed;
  // until the encoder moves again or the drive steps (drive_changed). A step without a
  // fresh encoder sample keeps the last decision; without an encoder nothing is held. A
  // motion is a change of more than encoder_noise (about a count of a quantized encoder).
  HoldWatch& hold = hold_;
  if (!encoder) return hold.held;
  const bool demands = !history_.empty() && !holds_at_rest(history_.back().x, voltage);
  const double direction = demands ? sign(voltage) : 0.0;
  if (direction != hold.demand_direction) {
    hold.demand_direction = direction;
    hold.demand_since = t_end;
  }
  if (!hold.has_position || std::abs(*encoder - hold.position) > p_.encoder_noise) {
    const double moved = hold.has_position ? sign(*encoder - hold.position) : 0.0;
    // Two motions in a row under this drive and the same way give the encoder's interval
    // at this speed; the first after a rest, a reversal or a drive step gives none.
    hold.interval = hold.has_position && moved == hold.moved_direction && hold.moved_t >= hold.demand_since
                        ? t_end - hold.moved_t
                        : 0.0;
    hold.has_position = true;
    hold.position = *encoder;
    hold.moved_t = t_end;
    hold.moved_direction = moved;
  }
  hold.held = false;
  if (!demands) return false;
  const double still = t_end - hold.moved_t;
  if (hold.moved_direction == direction && hold.interval > 0)
    hold.held = still >= std::max(kHeldAfter, 5.0 * hold.interval);
  else
    hold.held = t_end - std::max(hold.demand_since, hold.moved_t) >= p_.motor.time_constant;
  return hold.held;
}

FrameResult ModalFilter::camera(double t_capture, double deflection) {
  // The step whose span (t - h, t] holds the capture time; the first entry is the oldest
  // state kept, so a frame must fall after it.
  if (history_.size() < 2 || t_capture <= history_.front().t) return FrameResult::too_old;
  auto it = std::lower_bound(history_.begin(), history_.end(), t_capture, [](const Entry& e, double t) { return e.t < t; });
  if (it == history_.end()) it = std::prev(history_.end());  // newer than the last step: applied at it (offset > 0)
  for (const Frame& f : it->frames)
    if (f.t_capture == t_capture) return FrameResult::duplicate;
  it->frames.push_back(Frame{t_capture, deflection});
  if (p_.acquire_frequency) {
    const double omega = acquire(t_capture, deflection);
    if (omega > 0) history_.back().reseed_omega = omega;
  }
  for (auto e = it; e != history_.end(); ++e) run_step(std::prev(e)->x, std::prev(e)->P, std::prev(e)->encoder_missed, *e);
  return FrameResult::applied;
}

double ModalFilter::acquire(double t, double w) {
  Acquisition& a = acquisition_;
  if (a.has_last && t <= a.last_t) return 0.0;  // out of order: crossings need the frames in turn
  const State& now = history_.back().x;
  const double r = w - now(G) * now(A) / now(S);  // about the quasi-static deflection
  const double min_peak = std::max(kAcquirePeak, 10.0 * p_.camera_noise);
  double omega = 0.0;
  if (a.has_last && r != 0.0 && (a.last_r > 0) != (r > 0)) {
    const double tc = a.last_t + (t - a.last_t) * a.last_r / (a.last_r - r);
    if (a.last_cross >= 0 && a.peak >= min_peak) {
      a.half_periods.push_back(tc - a.last_cross);
      if (a.half_periods.size() > 3) a.half_periods.pop_front();
    } else {
      a.half_periods.clear();  // a crossing of noise, or the first: start counting again
    }
    a.last_cross = tc;
    a.peak = 0.0;
    if (a.half_periods.size() == 3) {
      const auto [lo, hi] = std::minmax_element(a.half_periods.begin(), a.half_periods.end());
      const double mean = (a.half_periods[0] + a.half_periods[1] + a.half_periods[2]) / 3.0;
      const double measured = std::numbers::pi / mean, current = std::sqrt(now(S));
      if (*hi < 1.15 * *lo && std::abs(measured / current - 1.0) > std::max(0.1, 3.0 * p_.omega_sd)) {
        omega = measured;
        a.half_periods.clear();
      }
    }
  }
  a.peak = std::max(a.peak, std::abs(r));
  a.has_last = true;
  a.last_t = t;
  a.last_r = r;
  return omega;
}

double ModalFilter::predict(double horizon, const VoltageAt& voltage, double* variance) const {
  const Entry& now = history_.back();
  State x = now.x;
  const int n = std::max(0, static_cast<int>(std::lround(horizon / h_)));
  // A platform held against its drive stays held over the horizon (its release is not
  // foreseeable) unless the drive changes in it (a planned step).
  bool held = now.held;
  const double u_now = n > 0 ? voltage(now.t) : 0.0;
  for (int k = 0; k < n; ++k) {
    const double u = voltage(now.t + k * h_);
    if (u != u_now) held = false;
    advance_mean(x, u, held, nullptr, nullptr);
  }
  if (variance) {
    // The beam's 2x2 block carried with the frozen frequency and damping: what the horizon
    // adds to the error of w now (the platform's share is left out).
    const double s = now.x(S), z = now.x(Z), h = h_, qb = p_.beam_noise * p_.beam_noise * h_;
    const double f00 = 1.0 - h * h * s, f01 = h * (1.0 - h * z), f10 = -h * s, f11 = 1.0 - h * z;
    double p00 = now.P(W, W), p01 = now.P(W, WD), p11 = now.P(WD, WD);
    for (int k = 0; k < n; ++k) {
      const double a00 = f00 * p00 + f01 * p01, a01 = f00 * p01 + f01 * p11;
      const double a10 = f10 * p00 + f11 * p01, a11 = f10 * p01 + f11 * p11;
      p00 = a00 * f00 + a01 * f01 + h * h * qb;
      p01 = a00 * f10 + a01 * f11 + h * qb;
      p11 = a10 * f10 + a11 * f11 + qb;
    }
    *variance = p00;
  }
  return x(W);
}

}  // namespace tipcast::predict
