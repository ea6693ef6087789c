// Motor constant identification (thesis sections 3.7.1-3.7.5, 4.4.1): least squares with Eigen.
//
// Where the thesis's own numbers do not follow from its equations, this implements the
// equations (the notes are kept next to the code that is affected):
//  - 4.4.1 III gives L = 1.9 mH from "0 to 0.034 A in the first 2.6 ms at 1.34 V" with
//    V = L dI/dt (eq. 3.133); that slope gives L = 1.34 V / (0.034 A / 2.6 ms) = 0.102 H.
//    With L = 1.9 mH and R = 4.36 ohm the rise would be over (L/R = 0.44 ms) long before 2.6 ms.
//  - 4.4.1 III gives J = 0.08083 kg m^2 from 0.9466 rad/s^2 at 0.202 A with eq. 3.16 and
//    negligible friction; k_i I / (dw/dt) = 0.1297 * 0.202 / 0.9466 = 0.0277 kg m^2.
//  - 4.4.1 I gives k_e in "rad/s/V" but as the slope of V against w (eq. 3.13), i.e. V s/rad;
//    in SI units k_e and k_i would be equal for an ideal motor, and 0.482 vs 0.1297 are not.
//  - 4.4.1 V: the peak current 0.3153 A at a 1.34 V step is about V/R (0.307 A), the stall
//    current, so a step well above breakaway measures R rather than T_static. The breakaway
//    test here is a step just above the breakaway voltage, where k_i I_peak ~ T_static.
//  - 4.4.1 V calls the decay of the current after the peak "Stribeck"; with eq. 3.15-3.18 that
//    decay is mostly the back-EMF building up, time constant J R / (k_i k_e + R v) (1.8 s for
//    J = 0.0277, 5.3 s for J = 0.08083, against the 166.6 ms reported). What is estimated is
//    the time constant of that decay, as measured in the thesis.
#include "tipcast/models/motor_identification.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <sstream>

#include <Eigen/Dense>

#include "levenberg_marquardt.hpp"
#include "tipcast/sdk/text.hpp"

namespace tipcast::models {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Condition number (columns scaled to unit norm) above which a fit is not determined.
constexpr double kMaxCondition = 1e4;
/// An operating range narrower than this fraction of its magnitude counts as one point.
constexpr double kMinRelativeSpan = 0.05;
/// Residual evaluations a nonlinear fit may spend (a fit here has 1 to 3 parameters).
constexpr int kMaxFitEvaluations = 1000;

constexpr std::array<std::string_view, 6> kTestNames = {"steady", "torque", "stall_rise",
                                                         "spinup", "no_load", "breakaway"};
constexpr std::array<std::string_view, 6> kColumns = {"test", "t", "voltage", "current", "speed", "torque"};

std::string num(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string test_list() {
  std::string out;
  for (std::size_t i = 0; i < kTestNames.size(); ++i) out.append(i ? ", " : "").append(kTestNames[i]);
  return out;
}

// ---------------------------------------------------------------- CSV

std::optional<double> parse_number(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

MotorDataError data_error(const std::string& source, std::size_t line, const std::string& message) {
  std::string text = source;
  text.append(":").append(std::to_string(line)).append(": ").append(message);
  return MotorDataError(text);
}

// ---------------------------------------------------------------- fits

struct Field {
  double MotorSample::*member;
  const char* name;
};
constexpr Field kT{&MotorSample::t, "t"};
constexpr Field kVoltage{&MotorSample::voltage, "voltage"};
constexpr Field kCurrent{&MotorSample::current, "current"};
constexpr Field kSpeed{&MotorSample::speed, "speed"};
constexpr Field kTorque{&MotorSample::torque, "torque"};

std::string where(const MotorSample& s, std::size_t index) {
  std::string out = s.line ? std::string("line ") : std::string("sample ");
  return out.append(std::to_string(s.line ? s.line : index + 1));
}

std::vector<MotorSample> of_test(std::span<const MotorSample> samples, MotorTest test) {
  std::vector<MotorSample> out;
  for (const auto& s : samples) {
    if (s.test == test) out.push_back(s);
  }
  return out;
}

/// The first needed cell that is empty or not finite, as an error text; empty when all are.
std::string missing_cell(const std::vector<MotorSample>& rows, std::initializer_list<Field> fields) {
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (const Field& f : fields) {
      if (!std::isfinite(rows[i].*f.member)) {
        std::string out = where(rows[i], i);
        return out.append(": ").append(f.name).append(" is empty or not finite");
      }
    }
  }
  return {};
}

/// Time must increase strictly through a record.
std::string time_error(const std::vector<MotorSample>& rows) {
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (!(rows[i].t > rows[i - 1].t)) {
      std::string out = where(rows[i], i);
      return out.append(": t goes backwards or repeats (")
          .append(num(rows[i].t))
          .append(" s after ")
          .append(num(rows[i - 1].t))
          .append(" s); the rows of a test must be one record in time order");
    }
  }
  return {};
}

Eigen::VectorXd column(const std::vector<MotorSample>& rows, const Field& f) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) v(static_cast<Eigen::Index>(i)) = rows[i].*f.member;
  return v;
}

/// Empty when x spans a usable range; otherwise why not (zero variance or one operating point).
std::string span_error(const Eigen::VectorXd& x, const char* what, const char* unit) {
  const double lo = x.minCoeff(), hi = x.maxCoeff();
  std::string out = "every sample has the same ";
  if (hi == lo) return out.append(what).append(" (").append(num(lo)).append(" ").append(unit).append(", zero variance)");
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo > kMinRelativeSpan * magnitude) return {};
  out = "all samples are at one ";
  return out.append(what)
      .append(" (")
      .append(num(lo))
      .append(" to ")
      .append(num(hi))
      .append(" ")
      .append(unit)
      .append("): the slope is not determined; test over a wider range");
}

std::string too_few(std::size_t n, std::size_t need, const char* test) {
  std::string out = "too few samples: ";
  out.append(std::to_string(n)).append(" ").append(test).append(" sample");
  out.append(n == 1 ? "" : "s").append(", need at least ").append(std::to_string(need));
  return out;
}

/// Column-scaled SVD of a design matrix: parameter covariance (for unit residual variance) and
/// the condition number. Returns false when a column is zero.
bool design_covariance(const Eigen::MatrixXd& x, Eigen::MatrixXd& cov, double& condition) {
  const Eigen::VectorXd scale = x.colwise().norm().transpose();
  if ((scale.array() <= 0.0).any() || !scale.allFinite()) return false;
  const Eigen::MatrixXd xs = x * scale.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(xs, Eigen::ComputeThinV);
  const Eigen::VectorXd& sv = svd.singularValues();
  condition = sv(sv.size() - 1) > 0.0 ? sv(0) / sv(sv.size() - 1) : std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd& v = svd.matrixV();
  const Eigen::MatrixXd cov_scaled = v * sv.array().square().inverse().matrix().asDiagonal() * v.transpose();
  cov = scale.cwiseInverse().asDiagonal() * cov_scaled * scale.cwiseInverse().asDiagonal();
  return true;
}

struct Fit {
  Eigen::VectorXd coef;
  Eigen::VectorXd se;
  Eigen::MatrixXd cov;
  double rms = kNaN;  ///< sqrt(RSS / n)
  std::string error;
};

std::string conditioning_error(double condition) {
  std::string out = "the samples do not separate the unknowns (condition number ";
  return out.append(num(condition)).append(")");
}

/// Ordinary least squares y = X b, with standard errors from sigma^2 (X'X)^-1.
Fit least_squares(const Eigen::MatrixXd& x, const Eigen::VectorXd& y) {
  Fit fit;
  const auto n = x.rows(), p = x.cols();
  if (n <= p) {
    fit.error = "too few samples for the fit";
    return fit;
  }
  double condition = 0.0;
  if (!design_covariance(x, fit.cov, condition)) {
    fit.error = "a regressor is zero in every sample";
    return fit;
  }
  if (!(condition < kMaxCondition)) {
    fit.error = conditioning_error(condition);
    return fit;
  }
  fit.coef = x.colPivHouseholderQr().solve(y);
  const double rss = (y - x * fit.coef).squaredNorm();
  const double sigma2 = rss / static_cast<double>(n - p);
  fit.cov *= sigma2;
  fit.se = fit.cov.diagonal().cwiseSqrt();
  fit.rms = std::sqrt(rss / static_cast<double>(n));
  return fit;
}

/// model(p, f, jac): values f and Jacobian df/dp at p.
using Model = std::function<void(const Eigen::VectorXd&, Eigen::VectorXd&, Eigen::MatrixXd&)>;

/// Levenberg-Marquardt (Eigen's) on sum (y - f(p))^2, standard errors from sigma^2 (J'J)^-1 at
/// the optimum.
Fit nonlinear_least_squares(const Model& model, const Eigen::VectorXd& y, Eigen::VectorXd p) {
  Fit fit;
  const auto n = y.size(), m = p.size();
  if (n <= m) {
    fit.error = "too few samples for the fit";
    return fit;
  }
  Eigen::VectorXd f(n);
  Eigen::MatrixXd jac(n, m);
  model(p, f, jac);
  if (!std::isfinite((y - f).squaredNorm()) || !jac.allFinite()) {
    fit.error = "the fit cannot start (non-finite model at the initial guess)";
    return fit;
  }
  detail::ModelResiduals residuals(model, y, m);
  detail::SolverOptions options;
  options.max_evaluations = kMaxFitEvaluations;
  const double cost = detail::minimize(residuals, p, options).rss;
  if (!std::isfinite(cost)) {
    fit.error = "the fit diverged (no finite solution)";
    return fit;
  }
  model(p, f, jac);
  double condition = 0.0;
  if (!design_covariance(jac, fit.cov, condition)) {
    fit.error = "the model does not depend on a parameter at the fitted point";
    return fit;
  }
  if (!(condition < kMaxCondition)) {
    fit.error = conditioning_error(condition);
    return fit;
  }
  fit.coef = p;
  fit.cov *= cost / static_cast<double>(n - m);
  fit.se = fit.cov.diagonal().cwiseSqrt();
  fit.rms = std::sqrt(cost / static_cast<double>(n));
  return fit;
}

ConstantEstimate make(const char* symbol, const char* name, const char* unit, MotorTest test,
                      const char* residual_unit) {
  ConstantEstimate e;
  e.symbol = symbol;
  e.name = name;
  e.unit = unit;
  e.test = test;
  e.residual_unit = residual_unit;
  return e;
}

/// Stores value and standard error, or an error when the value is unphysical or undetermined.
void finish(ConstantEstimate& e, double value, double se, double rms, bool must_be_positive = true) {
  e.residual_rms = rms;
  if (!std::isfinite(value) || !std::isfinite(se)) {
    e.error = "the fit gives no finite estimate";
    return;
  }
  if (must_be_positive && value <= 0.0) {
    e.error = "the estimate ";
    e.error.append(num(value)).append(" ").append(e.unit).append(" is not positive: the data do not determine it");
    return;
  }
  if (must_be_positive && se > std::abs(value)) {
    e.error = "not determined: the standard error ";
    e.error.append(num(se)).append(" ").append(e.unit).append(" exceeds the estimate ").append(num(value));
    return;
  }
  e.value = value;
  e.std_error = se;
}

std::string dependency_error(const ConstantEstimate* dep, const char* symbol, const char* test) {
  std::string out = "needs ";
  out.append(symbol);
  if (!dep) return out.append(" from a ").append(test).append(" test, and the data has none");
  return out.append(", which could not be determined (").append(dep->error).append(")");
}

bool usable(const ConstantEstimate* e) { return e && e->ok(); }

}  // namespace

// ---------------------------------------------------------------- names and CSV

std::string_view motor_test_name(MotorTest test) { return kTestNames[static_cast<std::size_t>(test)]; }

std::optional<MotorTest> parse_motor_test(std::string_view name) {
  for (std::size_t i = 0; i < kTestNames.size(); ++i) {
    if (kTestNames[i] == name) return static_cast<MotorTest>(i);
  }
  return std::nullopt;
}

std::string_view motor_csv_header() { return "test,t,voltage,current,speed,torque"; }

std::size_t MotorData::count(MotorTest test) const {
  return static_cast<std::size_t>(
      std::count_if(samples.begin(), samples.end(), [test](const MotorSample& s) { return s.test == test; }));
}

MotorData parse_motor_csv(std::string_view text, const std::string& source) {
  MotorData data;
  data.source = source;
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  std::array<std::size_t, kColumns.size()> col{};
  std::size_t cells_per_row = 0;
  bool have_header = false;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = trim(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    std::vector<std::string> cells;
    try {
      cells = split_csv_cells(line);
    } catch (const std::invalid_argument& e) {
      throw data_error(source, line_no, e.what());
    }
    if (!have_header) {
      std::string missing;
      for (std::size_t k = 0; k < kColumns.size(); ++k) {
        const auto found = std::find(cells.begin(), cells.end(), kColumns[k]);
        if (found == cells.end()) {
          missing.append(missing.empty() ? "'" : ", '").append(kColumns[k]).append("'");
          continue;
        }
        if (std::find(found + 1, cells.end(), kColumns[k]) != cells.end()) {
          std::string msg = "column '";
          throw data_error(source, line_no, msg.append(kColumns[k]).append("' appears twice in the header"));
        }
        col[k] = static_cast<std::size_t>(found - cells.begin());
      }
      if (!missing.empty()) {
        std::string msg = "missing column ";
        msg.append(missing).append(" (the header must name ").append(motor_csv_header()).append(")");
        throw data_error(source, line_no, msg);
      }
      cells_per_row = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != cells_per_row) {
      std::string msg = "expected ";
      msg.append(std::to_string(cells_per_row)).append(" cells as in the header, found ").append(std::to_string(cells.size()));
      throw data_error(source, line_no, msg);
    }
    MotorSample s;
    s.line = line_no;
    const std::string& test = cells[col[0]];
    const auto parsed = parse_motor_test(test);
    if (!parsed) {
      std::string msg = "unknown test '";
      throw data_error(source, line_no, msg.append(test).append("' (expected one of ").append(test_list()).append(")"));
    }
    s.test = *parsed;
    double* targets[] = {&s.t, &s.voltage, &s.current, &s.speed, &s.torque};
    for (std::size_t k = 1; k < kColumns.size(); ++k) {
      const std::string& cell = cells[col[k]];
      if (cell.empty()) continue;
      const auto v = parse_number(cell);
      if (!v) {
        std::string msg = "column '";
        throw data_error(source, line_no, msg.append(kColumns[k]).append("': '").append(cell).append("' is not a number"));
      }
      *targets[k - 1] = *v;
    }
    data.samples.push_back(s);
  }
  if (!have_header) {
    std::string msg = source;
    throw MotorDataError(msg.append(": no header row (expected ").append(motor_csv_header()).append(")"));
  }
  return data;
}

MotorData read_motor_csv(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    std::string msg = path;
    throw MotorDataError(msg.append(": is a directory, not a CSV file"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::string msg = path;
    throw MotorDataError(msg.append(": cannot open: ").append(std::strerror(errno)));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    std::string msg = path;
    throw MotorDataError(msg.append(": read error"));
  }
  return parse_motor_csv(text.str(), path);
}

// ---------------------------------------------------------------- identification

SteadyStateFit identify_back_emf_and_resistance(std::span<const MotorSample> samples) {
  SteadyStateFit out;
  out.ke = make("k_e", "back-EMF constant", "V s/rad", MotorTest::steady, "V");
  out.resistance = make("R", "armature resistance", "ohm", MotorTest::steady, "V");
  const auto rows = of_test(samples, MotorTest::steady);
  out.ke.samples = out.resistance.samples = rows.size();
  out.ke.method = out.resistance.method = "least squares V = R I + k_e w over steady states (eq. 3.132)";
  auto fail = [&](const std::string& why) {
    out.ke.error = out.resistance.error = why;
    return out;
  };
  if (auto e = missing_cell(rows, {kVoltage, kCurrent, kSpeed}); !e.empty()) return fail(e);
  const Eigen::VectorXd v = column(rows, kVoltage), i = column(rows, kCurrent), w = column(rows, kSpeed);
  if (rows.empty()) return fail(too_few(0, 3, "steady"));
  if ((w.array() == 0.0).all()) {
    // Locked rotor only (4.4.1 I: "V = RI at stall"): R is determined, k_e is not.
    out.ke.error = "no steady sample has the rotor turning (every speed is 0)";
    out.resistance.method = "least squares V = R I over locked-rotor samples (eq. 3.132, w = 0)";
    if (rows.size() < 2) {
      out.resistance.error = too_few(rows.size(), 2, "steady");
      return out;
    }
    const Fit fit = least_squares(i, v);
    if (!fit.error.empty()) {
      out.resistance.error = fit.error;
      return out;
    }
    finish(out.resistance, fit.coef(0), fit.se(0), fit.rms);
    return out;
  }
  if (rows.size() < 3) return fail(too_few(rows.size(), 3, "steady"));
  // R and k_e separate only when the ratio of speed to current differs between samples.
  const double i_scale = std::sqrt(i.squaredNorm() / static_cast<double>(i.size()));
  const double w_scale = std::sqrt(w.squaredNorm() / static_cast<double>(w.size()));
  if (i_scale > 0.0) {
    double lo = 10.0, hi = -10.0;
    for (Eigen::Index k = 0; k < i.size(); ++k) {
      const double angle = std::atan2(w(k) / w_scale, i(k) / i_scale);
      lo = std::min(lo, angle);
      hi = std::max(hi, angle);
    }
    if (hi - lo < kMinRelativeSpan) {
      return fail(
          "every steady sample is at one operating point (speed/current ratio hardly varies): R and k_e are not "
          "separable; add locked-rotor or loaded samples or other voltages");
    }
  }
  Eigen::MatrixXd x(i.size(), 2);
  x << i, w;
  const Fit fit = least_squares(x, v);
  if (!fit.error.empty()) return fail(fit.error);
  finish(out.resistance, fit.coef(0), fit.se(0), fit.rms);
  finish(out.ke, fit.coef(1), fit.se(1), fit.rms);
  return out;
}

TorqueFit identify_torque_constant(std::span<const MotorSample> samples) {
  TorqueFit out;
  out.ki = make("k_i", "torque constant", "N m/A", MotorTest::torque, "N m");
  out.offset = make("tau_0", "torque offset (intercept)", "N m", MotorTest::torque, "N m");
  const auto rows = of_test(samples, MotorTest::torque);
  out.ki.samples = out.offset.samples = rows.size();
  out.ki.method = out.offset.method = "least squares torque = k_i I + tau_0 (eq. 3.14, section 3.7.2)";
  auto fail = [&](const std::string& why) {
    out.ki.error = out.offset.error = why;
    return out;
  };
  if (auto e = missing_cell(rows, {kCurrent, kTorque}); !e.empty()) return fail(e);
  if (rows.size() < 3) return fail(too_few(rows.size(), 3, "torque"));
  const Eigen::VectorXd i = column(rows, kCurrent), tau = column(rows, kTorque);
  if (auto e = span_error(i, "current", "A"); !e.empty()) return fail(e);
  Eigen::MatrixXd x(i.size(), 2);
  x << i, Eigen::VectorXd::Ones(i.size());
  const Fit fit = least_squares(x, tau);
  if (!fit.error.empty()) return fail(fit.error);
  finish(out.ki, fit.coef(0), fit.se(0), fit.rms);
  finish(out.offset, fit.coef(1), fit.se(1), fit.rms, false);
  return out;
}

ConstantEstimate identify_inductance(std::span<const MotorSample> samples, const ConstantEstimate* resistance) {
  ConstantEstimate out = make("L", "armature inductance", "H", MotorTest::stall_rise, "A");
  const auto rows = of_test(samples, MotorTest::stall_rise);
  out.samples = rows.size();
  if (auto e = missing_cell(rows, {kT, kVoltage, kCurrent}); !e.empty()) {
    out.error = e;
    return out;
  }
  if (auto e = time_error(rows); !e.empty()) {
    out.error = e;
    return out;
  }
  if (rows.size() < 4) {
    out.error = too_few(rows.size(), 4, "stall_rise");
    return out;
  }
  const Eigen::VectorXd volts = column(rows, kVoltage), i = column(rows, kCurrent);
  const Eigen::VectorXd s = (column(rows, kT).array() - rows.front().t).matrix();
  const double v = volts.mean();
  if (v == 0.0) {
    out.error = "the step voltage is 0";
    return out;
  }
  if (volts.maxCoeff() - volts.minCoeff() > 0.1 * std::abs(v)) {
    out.error = "the voltage is not a constant step (";
    out.error.append(num(volts.minCoeff())).append(" to ").append(num(volts.maxCoeff())).append(" V)");
    return out;
  }
  if (usable(resistance)) {
    // First-order rise at stall (eq. 3.15 with w = 0): I = V/R (1 - exp(-t R / L)); one unknown,
    // tau = L / R, fitted as log(tau) so that it stays positive.
    const double r = resistance->value, i_end = v / r;
    out.method = "fit of I = V/R (1 - exp(-R t / L)) at stall (eq. 3.15), R from the steady test";
    double tau0 = s(s.size() - 1) / 2.0;
    for (Eigen::Index k = 1; k < s.size(); ++k) {
      if (i(k) / i_end >= 1.0 - std::exp(-1.0)) {
        tau0 = s(k);
        break;
      }
    }
    const Model model = [&](const Eigen::VectorXd& p, Eigen::VectorXd& f, Eigen::MatrixXd& jac) {
      const double tau = std::exp(p(0));
      const Eigen::ArrayXd decay = (-s.array() / tau).exp();
      f = (i_end * (1.0 - decay)).matrix();
      jac.col(0) = (-i_end * decay * s.array() / tau).matrix();
    };
    Eigen::VectorXd p0(1);
    p0 << std::log(tau0);
    const Fit fit = nonlinear_least_squares(model, i, p0);
    if (!fit.error.empty()) {
      out.error = fit.error;
      return out;
    }
    const double tau = std::exp(fit.coef(0)), se_tau = tau * fit.se(0);
    const double se_r = std::isfinite(resistance->std_error) ? resistance->std_error : 0.0;
    finish(out, r * tau, std::hypot(r * se_tau, tau * se_r), fit.rms);
    if (out.ok() && tau > 2.0 * s(s.size() - 1)) {
      out.error = "the record (";
      out.error.append(num(s(s.size() - 1))).append(" s) is much shorter than the rise time L/R = ").append(num(tau));
      out.error.append(" s; the current does not approach V/R = ").append(num(i_end)).append(" A");
      out.value = out.std_error = kNaN;
    }
    return out;
  }
  // Without R, eq. 3.133 as in the thesis: V = L dI/dt at the start, where R I is still small.
  // The slope at t = 0 comes from a quadratic fit over the first 30 % of the rise, which takes
  // out most of the bend of the exponential.
  out.method = "initial slope V = L dI/dt (eq. 3.133), quadratic fit of the first 30 % of the rise";
  out.method.append(resistance ? " (R not determined)" : " (no steady test for R)");
  const double limit = 0.3 * i.maxCoeff();
  Eigen::Index n = 0;
  while (n < i.size() && i(n) <= limit) ++n;
  if (n < 3) {
    out.error = "too few samples in the first 30 % of the rise (";
    out.error.append(std::to_string(n)).append(", need at least 3): sample faster, or give a steady test for R");
    out.samples = static_cast<std::size_t>(n);
    return out;
  }
  out.samples = static_cast<std::size_t>(n);
  Eigen::MatrixXd x(n, 2);
  x << s.head(n), s.head(n).array().square().matrix();
  const Fit fit = least_squares(x, i.head(n));
  if (!fit.error.empty()) {
    out.error = fit.error;
    return out;
  }
  const double slope = fit.coef(0);
  if (!(slope > 0.0)) {
    out.error = "the current does not rise at the start (initial slope ";
    out.error.append(num(slope)).append(" A/s)");
    return out;
  }
  finish(out, v / slope, std::abs(v) * fit.se(0) / (slope * slope), fit.rms);
  return out;
}

FrictionFit identify_viscous_coulomb(std::span<const MotorSample> samples, const ConstantEstimate* ki) {
  FrictionFit out;
  out.viscous = make("v", "viscous friction coefficient", "N m s/rad", MotorTest::no_load, "N m");
  out.coulomb = make("T_c", "Coulomb friction torque", "N m", MotorTest::no_load, "N m");
  const auto rows = of_test(samples, MotorTest::no_load);
  out.viscous.samples = out.coulomb.samples = rows.size();
  out.viscous.method = out.coulomb.method = "least squares k_i I = v w + T_c sign(w) at no-load steady states (eq. 3.16, 3.18)";
  auto fail = [&](const std::string& why) {
    out.viscous.error = out.coulomb.error = why;
    return out;
  };
  if (auto e = missing_cell(rows, {kCurrent, kSpeed}); !e.empty()) return fail(e);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows[k].speed == 0.0) return fail(where(rows[k], k).append(": speed is 0; the no-load test needs the rotor turning"));
  }
  if (rows.size() < 3) return fail(too_few(rows.size(), 3, "no_load"));
  const Eigen::VectorXd i = column(rows, kCurrent), w = column(rows, kSpeed);
  if (auto e = span_error(w.cwiseAbs(), "speed", "rad/s"); !e.empty()) return fail(e);
  if (!usable(ki)) return fail(dependency_error(ki, "k_i", "torque"));
  Eigen::MatrixXd x(w.size(), 2);
  x << w, w.array().sign().matrix();
  const Fit fit = least_squares(x, i);
  if (!fit.error.empty()) return fail(fit.error);
  const double k = ki->value, se_k = ki->std_error;
  finish(out.viscous, k * fit.coef(0), std::hypot(k * fit.se(0), fit.coef(0) * se_k), k * fit.rms);
  finish(out.coulomb, k * fit.coef(1), std::hypot(k * fit.se(1), fit.coef(1) * se_k), k * fit.rms);
  return out;
}

ConstantEstimate identify_inertia(std::span<const MotorSample> samples, const ConstantEstimate* ki,
                                  const FrictionFit* friction) {
  ConstantEstimate out = make("J", "motor inertia", "kg m^2", MotorTest::spinup, "N m s");
  const auto rows = of_test(samples, MotorTest::spinup);
  out.samples = rows.size();
  if (auto e = missing_cell(rows, {kT, kCurrent, kSpeed}); !e.empty()) {
    out.error = e;
    return out;
  }
  if (auto e = time_error(rows); !e.empty()) {
    out.error = e;
    return out;
  }
  if (rows.size() < 5) {
    out.error = too_few(rows.size(), 5, "spinup");
    return out;
  }
  const Eigen::VectorXd t = column(rows, kT), i = column(rows, kCurrent), w = column(rows, kSpeed);
  if (auto e = span_error(w, "speed", "rad/s"); !e.empty()) {
    out.error = e.append(" (a spin-up record must show the speed changing)");
    return out;
  }
  if (!usable(ki)) {
    out.error = dependency_error(ki, "k_i", "torque");
    return out;
  }
  // Eq. 3.16 integrated over the record, so that the speed need not be differentiated:
  //   J (w(t) - w(t0)) = integral from t0 to t of (k_i I - T_fr(w)) dt,
  // fitted as y = J w + c with the integral y by the trapezoid rule.
  // (4.4.1 III: J = 0.08083 kg m^2 from 0.9466 rad/s^2 at 0.202 A does not follow from this
  // equation, which gives 0.1297 * 0.202 / 0.9466 = 0.0277 kg m^2.)
  const bool with_friction = friction && friction->viscous.ok() && friction->coulomb.ok();
  const double v = with_friction ? friction->viscous.value : 0.0;
  const double tc = with_friction ? friction->coulomb.value : 0.0;
  const Eigen::ArrayXd net = ki->value * i.array() - v * w.array() - tc * w.array().sign();
  Eigen::VectorXd y(t.size());
  y(0) = 0.0;
  for (Eigen::Index k = 1; k < t.size(); ++k) y(k) = y(k - 1) + 0.5 * (net(k) + net(k - 1)) * (t(k) - t(k - 1));
  Eigen::MatrixXd x(t.size(), 2);
  x << w, Eigen::VectorXd::Ones(t.size());
  const Fit fit = least_squares(x, y);
  out.method = "J (w - w0) = integral of (k_i I - v w - T_c) dt over the spin-up (eq. 3.16)";
  out.method.append(with_friction ? ", friction from the no_load test" : ", friction neglected (not identified)");
  if (!fit.error.empty()) {
    out.error = fit.error;
    return out;
  }
  const double j = fit.coef(0);
  const double rel_ki = std::isfinite(ki->std_error) ? ki->std_error / ki->value : 0.0;
  finish(out, j, std::hypot(fit.se(0), j * rel_ki), fit.rms);
  return out;
}

BreakawayFit identify_breakaway(std::span<const MotorSample> samples, const ConstantEstimate* ki) {
  BreakawayFit out;
  out.static_torque = make("T_static", "static friction torque", "N m", MotorTest::breakaway, "A");
  out.stribeck_time = make("t_stribeck", "Stribeck decay time", "s", MotorTest::breakaway, "A");
  const auto rows = of_test(samples, MotorTest::breakaway);
  out.static_torque.samples = out.stribeck_time.samples = rows.size();
  out.static_torque.method = "k_i times the peak current of the exponential fitted from the breakaway peak (eq. 3.18, 3.7.5)";
  out.stribeck_time.method = "time constant of I = I_end + A exp(-(t - t_peak) / t_stribeck) after the peak (3.7.5)";
  auto fail = [&](const std::string& why) {
    out.static_torque.error = out.stribeck_time.error = why;
    return out;
  };
  if (auto e = missing_cell(rows, {kT, kCurrent}); !e.empty()) return fail(e);
  if (auto e = time_error(rows); !e.empty()) return fail(e);
  if (rows.size() < 6) return fail(too_few(rows.size(), 6, "breakaway"));
  const Eigen::VectorXd t = column(rows, kT), i = column(rows, kCurrent);
  const auto n = t.size();
  Eigen::Index peak = 0;
  i.maxCoeff(&peak);
  if (n - peak < 5) {
    return fail(where(rows[static_cast<std::size_t>(peak)], static_cast<std::size_t>(peak))
                    .append(": the current peaks at the end of the record; no decay after the peak to fit"));
  }
  // Decay from `start` on: parameters (I_end, A, log tau).
  auto fit_from = [&](Eigen::Index start, Fit& fit) -> std::string {
    const Eigen::Index m = n - start;
    const Eigen::VectorXd s = (t.tail(m).array() - t(start)).matrix();
    const Eigen::VectorXd y = i.tail(m);
    const Eigen::Index tail = std::max<Eigen::Index>(3, m / 10);
    const double end0 = y.tail(tail).mean(), a0 = y(0) - end0;
    if (!(a0 > 0.0)) return "the current does not decay after the peak";
    double tau0 = s(m - 1) / 2.0;
    for (Eigen::Index k = 1; k < m; ++k) {
      if (y(k) <= end0 + a0 * std::exp(-1.0)) {
        tau0 = std::max(s(k), s(1));
        break;
      }
    }
    const Model model = [&](const Eigen::VectorXd& p, Eigen::VectorXd& f, Eigen::MatrixXd& jac) {
      const double tau = std::exp(p(2));
      const Eigen::ArrayXd decay = (-s.array() / tau).exp();
      f = (p(0) + p(1) * decay).matrix();
      jac.col(0).setOnes();
      jac.col(1) = decay.matrix();
      jac.col(2) = (p(1) * decay * s.array() / tau).matrix();
    };
    Eigen::VectorXd p0(3);
    p0 << end0, a0, std::log(tau0);
    fit = nonlinear_least_squares(model, y, p0);
    return fit.error;
  };
  Fit fit;
  if (auto e = fit_from(peak, fit); !e.empty()) return fail(e);
  // The largest sample is a noisy pick on a flat top: walk back over the earlier samples that
  // lie on the fitted decay (within 3 sigma) and refit from the first of them.
  Eigen::Index start = peak;
  {
    const double tau = std::exp(fit.coef(2));
    while (start > 0) {
      const double predicted = fit.coef(0) + fit.coef(1) * std::exp(-(t(start - 1) - t(peak)) / tau);
      if (std::abs(i(start - 1) - predicted) > 3.0 * fit.rms) break;
      --start;
    }
  }
  if (start != peak) {
    if (auto e = fit_from(start, fit); !e.empty()) return fail(e);
  }
  const auto used = static_cast<std::size_t>(n - start);
  out.static_torque.samples = out.stribeck_time.samples = used;
  const double tau = std::exp(fit.coef(2)), se_tau = tau * fit.se(2);
  const double record = t(n - 1) - t(start);
  finish(out.stribeck_time, tau, se_tau, fit.rms);
  if (out.stribeck_time.ok() && tau > record) {
    out.stribeck_time.error = "the record after the peak (";
    out.stribeck_time.error.append(num(record)).append(" s) is shorter than the fitted decay time ").append(num(tau));
    out.stribeck_time.error.append(" s; record until the current settles");
    out.stribeck_time.value = out.stribeck_time.std_error = kNaN;
  }
  if (!usable(ki)) {
    out.static_torque.error = dependency_error(ki, "k_i", "torque");
    out.static_torque.residual_rms = fit.rms;
    return out;
  }
  const double i_peak = fit.coef(0) + fit.coef(1);
  const double se_peak = std::sqrt(std::max(0.0, fit.cov(0, 0) + fit.cov(1, 1) + 2.0 * fit.cov(0, 1)));
  const double se_k = std::isfinite(ki->std_error) ? ki->std_error : 0.0;
  finish(out.static_torque, ki->value * i_peak, std::hypot(ki->value * se_peak, i_peak * se_k), fit.rms);
  return out;
}

const ConstantEstimate* MotorIdentification::find(std::string_view symbol) const {
  for (const auto& c : constants) {
    if (c.symbol == symbol) return &c;
  }
  return nullptr;
}

bool MotorIdentification::complete() const {
  return std::all_of(constants.begin(), constants.end(), [](const ConstantEstimate& c) { return c.ok(); });
}

MotorIdentification identify_motor(const MotorData& data) {
  const std::span<const MotorSample> all(data.samples);
  auto has = [&](MotorTest t) { return data.count(t) > 0; };
  std::optional<SteadyStateFit> steady;
  std::optional<TorqueFit> torque;
  std::optional<FrictionFit> friction;
  if (has(MotorTest::steady)) steady = identify_back_emf_and_resistance(all);
  if (has(MotorTest::torque)) torque = identify_torque_constant(all);
  const ConstantEstimate* r = steady ? &steady->resistance : nullptr;
  const ConstantEstimate* ki = torque ? &torque->ki : nullptr;
  if (has(MotorTest::no_load)) friction = identify_viscous_coulomb(all, ki);

  MotorIdentification out;
  if (steady) {
    out.constants.push_back(steady->ke);
    out.constants.push_back(steady->resistance);
  }
  if (torque) {
    out.constants.push_back(torque->ki);
    out.constants.push_back(torque->offset);
  }
  if (has(MotorTest::stall_rise)) out.constants.push_back(identify_inductance(all, r));
  if (has(MotorTest::spinup)) out.constants.push_back(identify_inertia(all, ki, friction ? &*friction : nullptr));
  if (friction) {
    out.constants.push_back(friction->viscous);
    out.constants.push_back(friction->coulomb);
  }
  if (has(MotorTest::breakaway)) {
    BreakawayFit b = identify_breakaway(all, ki);
    out.constants.push_back(b.static_torque);
    out.constants.push_back(b.stribeck_time);
  }
  return out;
}

}  // namespace tipcast::models
