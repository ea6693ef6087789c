// Identification of the DC motor constants from test data (thesis sections 3.7.1-3.7.5,
// results in 4.4.1 and Table 4.4), by least squares on the motor equations of section 3.4.1 a:
//
//   L dI/dt = V - R I - k_e w                  (eq. 3.15; steady state: V = R I + k_e w, eq. 3.132)
//   J dw/dt = k_i I - T_fr(w)                  (eq. 3.16, no coupling torque)
//   T_fr    = v w + T_c sign(w) when turning   (eq. 3.18 without the Stribeck term)
//
// Input: one CSV file with a header row naming the columns
//
//   test,t,voltage,current,speed,torque
//
// in SI units: t in s, voltage in V, current in A, speed in rad/s at the motor shaft, torque
// in N m at the motor shaft. The columns may come in any order; other columns are ignored;
// blank lines and lines starting with '#' are skipped. `test` names the experiment a row
// belongs to; each experiment needs only some cells, the others may be empty:
//
//   test        needs                   gives                     thesis
//   steady      voltage, current, speed k_e, R  (V = R I + k_e w)      3.7.1, 4.4.1 I
//   torque      current, torque         k_i, torque offset (slope)     3.7.2, 4.4.1 II
//   stall_rise  t, voltage, current     L (current rise, rotor locked) 3.7.3, 4.4.1 III
//   spinup      t, current, speed       J (released rotor speeding up) 3.7.3, 4.4.1 III
//   no_load     current, speed          v, T_c  (k_i I = v w + T_c)    3.7.4, 4.4.1 IV
//   breakaway   t, current              T_static, Stribeck decay time  3.7.5, 4.4.1 V
//
// steady:     steady-state samples at several operating points; stall (locked-rotor, speed 0)
//             and loaded samples make R and k_e well separated.
// torque:     a known load torque held by the motor, at several loads.
// stall_rise: rotor locked, a constant voltage step applied at the time of the first row;
//             the rows record the current rising from zero.
// spinup:     the rotor is held while the current settles, released at the first row; the
//             rows record current and speed while it speeds up.
// no_load:    steady state with nothing on the shaft, at several speeds.
// breakaway:  a voltage step just above the breakaway voltage at rest with no load; the rows
//             record the current peak at breakaway and its decay while the rotor speeds up.
// The rows of a time-series test (stall_rise, spinup, breakaway) are one record in time order.
//
// Each constant is an estimate with its standard error, the residual RMS of its fit and the
// number of samples used; a constant the data cannot determine (too few samples, one operating
// point, zero variance, non-finite or missing cells, time going backwards, a constant it depends
// on not identified) carries an error text instead, while the others are still estimated.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tipcast::models {

enum class MotorTest { steady, torque, stall_rise, spinup, no_load, breakaway };

inline constexpr MotorTest kMotorTests[] = {MotorTest::steady,  MotorTest::torque,  MotorTest::stall_rise,
                                            MotorTest::spinup,  MotorTest::no_load, MotorTest::breakaway};

std::string_view motor_test_name(MotorTest test);
std::optional<MotorTest> parse_motor_test(std::string_view name);

/// The CSV header row: "test,t,voltage,current,speed,torque".
std::string_view motor_csv_header();

/// One CSV row. An empty cell is NaN.
struct MotorSample {
  MotorTest test = MotorTest::steady;
  double t = std::numeric_limits<double>::quiet_NaN();        ///< s
  double voltage = std::numeric_limits<double>::quiet_NaN();  ///< V
  double current = std::numeric_limits<double>::quiet_NaN();  ///< A
  double speed = std::numeric_limits<double>::quiet_NaN();    ///< rad/s, motor shaft
  double torque = std::numeric_limits<double>::quiet_NaN();   ///< N m, motor shaft
  std::size_t line = 0;  ///< line in the CSV file (1-based), 0 when not read from a file
};

struct MotorData {
  std::string source;                ///< file name, for messages
  std::vector<MotorSample> samples;  ///< in file order
  std::size_t count(MotorTest test) const;
};

/// A file that cannot be read or is malformed; what() is "FILE:LINE: message" (or "FILE: ...").
class MotorDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses CSV text (see the file comment). Unknown test names, missing columns, a wrong number
/// of cells and non-numeric cells throw MotorDataError naming source:line. "nan" and "inf" are
/// numbers here; the estimation rejects them for the constants that would use them.
MotorData parse_motor_csv(std::string_view text, const std::string& source);
MotorData read_motor_csv(const std::string& path);

/// One identified constant.
struct ConstantEstimate {
  std::string symbol;  ///< "k_e", "R", "k_i", "tau_0", "L", "J", "v", "T_c", "T_static", "t_stribeck"
  std::string name;    ///< "back-EMF constant", ...
  std::string unit;    ///< SI unit of value and std_error
  MotorTest test = MotorTest::steady;  ///< the experiment it comes from
  double value = std::numeric_limits<double>::quiet_NaN();
  double std_error = std::numeric_limits<double>::quiet_NaN();     ///< 1-sigma standard error of value
  double residual_rms = std::numeric_limits<double>::quiet_NaN();  ///< RMS residual of the fit
  std::string residual_unit;                                        ///< unit of residual_rms
  std::size_t samples = 0;  ///< samples used (or offered, when not determined)
  std::string method;       ///< how it was estimated, one line
  std::string error;        ///< why it could not be determined; empty when estimated
  bool ok() const { return error.empty(); }
};

struct SteadyStateFit {
  ConstantEstimate ke;          ///< back-EMF constant, V s/rad
  ConstantEstimate resistance;  ///< armature resistance, ohm
};
struct TorqueFit {
  ConstantEstimate ki;      ///< torque constant, N m/A (slope of torque against current)
  ConstantEstimate offset;  ///< intercept of that line, N m (thesis: -0.00575)
};
struct FrictionFit {
  ConstantEstimate viscous;  ///< v, N m s/rad
  ConstantEstimate coulomb;  ///< T_c, N m
};
struct BreakawayFit {
  ConstantEstimate static_torque;  ///< T_static = k_i I_peak, N m
  ConstantEstimate stribeck_time;  ///< time constant of the current decay after the peak, s
};

// Each function uses the samples of its own test among `samples` and ignores the others.
// A dependency passed as nullptr or not ok() is "not identified".

/// V = R I + k_e w over steady samples (eq. 3.132).
SteadyStateFit identify_back_emf_and_resistance(std::span<const MotorSample> samples);
/// torque = k_i I + offset (section 3.7.2).
TorqueFit identify_torque_constant(std::span<const MotorSample> samples);
/// With R: fit I(t) = V/R (1 - exp(-R t / L)) to the stall rise. Without R: the initial slope,
/// V = L dI/dt at the start (eq. 3.133), from a quadratic fit of the first 30 % of the rise.
ConstantEstimate identify_inductance(std::span<const MotorSample> samples, const ConstantEstimate* resistance);
/// k_i I = v w + T_c sign(w) over no-load steady samples (needs k_i).
FrictionFit identify_viscous_coulomb(std::span<const MotorSample> samples, const ConstantEstimate* ki);
/// J (w(t) - w(t0)) = integral of (k_i I - v w - T_c sign(w)) dt over the spin-up (needs k_i;
/// friction is subtracted when both v and T_c are given, neglected otherwise as in 4.4.1 III).
ConstantEstimate identify_inertia(std::span<const MotorSample> samples, const ConstantEstimate* ki,
                                  const FrictionFit* friction);
/// I(t) = I_end + A exp(-(t - t_peak) / t_stribeck) from the peak on; T_static = k_i (I_end + A)
/// (the fitted peak current, needs k_i).
BreakawayFit identify_breakaway(std::span<const MotorSample> samples, const ConstantEstimate* ki);

struct MotorIdentification {
  /// In the order of Table 4.4; only the constants whose test is in the data.
  std::vector<ConstantEstimate> constants;
  const ConstantEstimate* find(std::string_view symbol) const;
  /// True when every listed constant was estimated.
  bool complete() const;
};

/// Runs every identification the data has samples for, passing k_i, R and the friction on.
MotorIdentification identify_motor(const MotorData& data);

}  // namespace tipcast::models
