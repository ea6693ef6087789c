// Synthetic motor test data for the identification tests: every experiment of thesis section
// 3.7 simulated with the DC motor equations (eq. 3.15, 3.16, 3.18) of a motor with known
// constants, plus seeded Gaussian measurement noise. Deterministic on every platform: the noise
// is Box-Muller on std::mt19937_64 (std::normal_distribution is implementation-defined).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "tipcast/models/motor_identification.hpp"

namespace motor_test_data {

using tipcast::models::MotorSample;
using tipcast::models::MotorTest;

/// Table 4.4 of the thesis, except J (see below).
struct TrueMotor {
  double ke = 0.482;    ///< V s/rad
  double r = 4.36;      ///< ohm
  double ki = 0.1297;   ///< N m/A
  double l = 0.0019;    ///< H
  /// Eq. 3.16 with the thesis's own measurement (0.9466 rad/s^2 at 0.202 A, friction
  /// negligible) gives 0.1297 * 0.202 / 0.9466 = 0.0277 kg m^2; Table 4.4 says 0.08083.
  double j = 0.0277;    ///< kg m^2
  double v = 0.00102;   ///< N m s/rad
  double tc = 0.00452;  ///< N m
  double ts = 0.00782;  ///< N m (breakaway)
  /// Slow time constant of the turning motor with L neglected: the current decays with it.
  double mechanical_time_constant() const { return j * r / (ki * ke + r * v); }
  /// Steady state turning at voltage V against load torque T: {current, speed}; speed <= 0
  /// means it does not turn.
  std::pair<double, double> steady(double voltage, double load) const {
    const double w = (ki * voltage - r * (tc + load)) / (r * v + ki * ke);
    return {(voltage - ke * w) / r, w};
  }
};

struct Noise {
  double voltage = 0.005;  ///< V
  double current = 0.001;  ///< A
  double speed = 0.02;     ///< rad/s
  double torque = 0.0002;  ///< N m
};

/// How much of each experiment to record.
struct Plan {
  std::uint64_t seed = 1;
  Noise noise;
  int steady_repeats = 3;
  int torque_repeats = 3;
  double stall_voltage = 1.34;  ///< V (4.4.1 III)
  double stall_dt = 20e-6, stall_duration = 3e-3;
  double spinup_voltage = 2.0;
  double spinup_dt = 10e-3, spinup_duration = 6.0;
  int no_load_repeats = 4;
  double breakaway_margin = 0.02;  ///< the step is this fraction above the breakaway voltage
  double breakaway_dt = 5e-3, breakaway_duration = 8.0;

  /// The committed example file: a few hundred rows.
  static Plan example() {
    Plan p;
    p.seed = 2026;
    p.steady_repeats = 2;
    p.torque_repeats = 2;
    p.stall_dt = 50e-6;
    p.stall_duration = 2.5e-3;
    p.spinup_dt = 60e-3;
    p.no_load_repeats = 2;
    p.breakaway_dt = 80e-3;
    return p;
  }
};

class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double operator()(double sigma) {
    if (has_spare_) {
      has_spare_ = false;
      return sigma * spare_;
    }
    const double u1 = uniform_open(), u2 = uniform_open();
    const double radius = std::sqrt(-2.0 * std::log(u1)), angle = 2.0 * M_PI * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return sigma * radius * std::cos(angle);
  }

 private:
  double uniform_open() { return (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53; }
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// The motor with the stick rule at rest (eq. 3.19): at rest it stays until k_i I exceeds the
/// breakaway torque; turning, T_fr = T_c + v w (no Stribeck term). Classical RK4.
struct Simulator {
  TrueMotor m;
  double current = 0.0, speed = 0.0;
  bool stuck = true;
  bool locked = false;  ///< rotor held (stall tests)

  void step(double voltage, double h) {
    if (stuck || locked) {
      auto di = [&](double i) { return (voltage - m.r * i) / m.l; };
      const double k1 = di(current), k2 = di(current + 0.5 * h * k1), k3 = di(current + 0.5 * h * k2),
                   k4 = di(current + h * k3);
      current += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
      if (!locked && m.ki * current > m.ts) stuck = false;
      return;
    }
    auto f = [&](double i, double w, double& di, double& dw) {
      di = (voltage - m.r * i - m.ke * w) / m.l;
      dw = (m.ki * i - m.tc - m.v * w) / m.j;
    };
    double i1, w1, i2, w2, i3, w3, i4, w4;
    f(current, speed, i1, w1);
    f(current + 0.5 * h * i1, speed + 0.5 * h * w1, i2, w2);
    f(current + 0.5 * h * i2, speed + 0.5 * h * w2, i3, w3);
    f(current + h * i3, speed + h * w3, i4, w4);
    current += h / 6.0 * (i1 + 2 * i2 + 2 * i3 + i4);
    speed += h / 6.0 * (w1 + 2 * w2 + 2 * w3 + w4);
    if (speed < 0.0) {
      speed = 0.0;
      stuck = true;
    }
  }
  /// Advances to `duration` seconds from now with steps of at most h.
  void advance(double voltage, double duration, double h) {
    const int n = std::max(1, static_cast<int>(std::ceil(duration / h - 1e-9)));
    for (int k = 0; k < n; ++k) step(voltage, duration / n);
  }
};

inline MotorSample sample(MotorTest test, double t, double voltage, double current, double speed, double torque) {
  MotorSample s;
  s.test = test;
  s.t = t;
  s.voltage = voltage;
  s.current = current;
  s.speed = speed;
  s.torque = torque;
  return s;
}

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

inline std::vector<MotorSample> steady_test(const TrueMotor& m, const Plan& p, Gaussian& g) {
  std::vector<MotorSample> out;
  // Locked rotor at low voltages (4.4.1 I: R from V = R I at stall) ...
  for (double v : {0.5, 1.0, 1.5, 2.0}) {
    for (int k = 0; k < p.steady_repeats; ++k) {
      out.push_back(sample(MotorTest::steady, kNone, v + g(p.noise.voltage), v / m.r + g(p.noise.current), 0.0, kNone));
    }
  }
  // ... and turning at 1..6 V with loads.
  for (double v = 1.0; v <= 6.0 + 1e-9; v += 1.0) {
    for (double load : {0.0, 0.01, 0.02, 0.04}) {
      const auto [i, w] = m.steady(v, load);
      if (w <= 0.5) continue;
      for (int k = 0; k < p.steady_repeats; ++k) {
        out.push_back(sample(MotorTest::steady, kNone, v + g(p.noise.voltage), i + g(p.noise.current),
                             w + g(p.noise.speed), kNone));
      }
    }
  }
  return out;
}

inline double torque_offset(const TrueMotor& m) { return -(m.tc + m.v * 0.5); }

inline std::vector<MotorSample> torque_test(const TrueMotor& m, const Plan& p, Gaussian& g) {
  // 10 g to 80 g on the 65 mm wheel (4.4.1 II), lifted slowly (0.5 rad/s): k_i I = T + T_c + v w.
  std::vector<MotorSample> out;
  for (int grams = 10; grams <= 80; grams += 10) {
    const double load = grams * 1e-3 * 9.81 * 0.0325;
    const double i = (load - torque_offset(m)) / m.ki;
    for (int k = 0; k < p.torque_repeats; ++k) {
      out.push_back(sample(MotorTest::torque, kNone, kNone, i + g(p.noise.current), kNone, load + g(p.noise.torque)));
    }
  }
  return out;
}

inline std::vector<MotorSample> stall_rise_test(const TrueMotor& m, const Plan& p, Gaussian& g) {
  Simulator sim{m};
  sim.locked = true;
  std::vector<MotorSample> out;
  const int n = static_cast<int>(std::lround(p.stall_duration / p.stall_dt));
  for (int k = 0; k <= n; ++k) {
    if (k) sim.advance(p.stall_voltage, p.stall_dt, 1e-6);
    out.push_back(sample(MotorTest::stall_rise, k * p.stall_dt, p.stall_voltage + g(p.noise.voltage),
                         sim.current + g(p.noise.current), kNone, kNone));
  }
  return out;
}

inline std::vector<MotorSample> spinup_test(const TrueMotor& m, const Plan& p, Gaussian& g) {
  // Held until the current settles at V/R, released at t = 0 (3.7.3).
  Simulator sim{m};
  sim.current = p.spinup_voltage / m.r;
  sim.stuck = false;
  std::vector<MotorSample> out;
  const int n = static_cast<int>(std::lround(p.spinup_duration / p.spinup_dt));
  for (int k = 0; k <= n; ++k) {
    if (k) sim.advance(p.spinup_voltage, p.spinup_dt, 20e-6);
    out.push_back(sample(MotorTest::spinup, k * p.spinup_dt, p.spinup_voltage + g(p.noise.voltage),
                         sim.current + g(p.noise.current), sim.speed + g(p.noise.speed), kNone));
  }
  return out;
}

inline std::vector<MotorSample> no_load_test(const TrueMotor& m, const Plan& p, Gaussian& g) {
  std::vector<MotorSample> out;
  for (double v = 1.0; v <= 6.0 + 1e-9; v += 0.5) {
    const auto [i, w] = m.steady(v, 0.0);
    for (int k = 0; k < p.no_load_repeats; ++k) {
      out.push_back(sample(MotorTest::no_load, kNone, v + g(p.noise.voltage), i + g(p.noise.current),
                           w + g(p.noise.speed), kNone));
    }
  }
  return out;
}

inline double breakaway_voltage(const TrueMotor& m, const Plan& p) { return (1.0 + p.breakaway_margin) * m.r * m.ts / m.ki; }

/// The noise-free peak current of the breakaway record (for checking the peak estimate).
inline double breakaway_peak_current(const TrueMotor& m, const Plan& p) {
  Simulator sim{m};
  double peak = 0.0;
  for (int k = 0; k < 20000; ++k) {
    sim.advance(breakaway_voltage(m, p), 1e-5, 1e-5);
    peak = std::max(peak, sim.current);
  }
  return peak;
}

inline std::vector<MotorSample> breakaway_test(const TrueMotor& m, const Plan& p, Gaussian& g) {
  Simulator sim{m};
  const double voltage = breakaway_voltage(m, p);
  std::vector<MotorSample> out;
  const int n = static_cast<int>(std::lround(p.breakaway_duration / p.breakaway_dt));
  for (int k = 0; k <= n; ++k) {
    if (k) sim.advance(voltage, p.breakaway_dt, 20e-6);
    out.push_back(sample(MotorTest::breakaway, k * p.breakaway_dt, voltage + g(p.noise.voltage),
                         sim.current + g(p.noise.current), sim.speed + g(p.noise.speed), kNone));
  }
  return out;
}

/// Every experiment, in the order of section 3.7.
inline std::vector<MotorSample> all_tests(const TrueMotor& m = {}, const Plan& p = {}) {
  Gaussian g(p.seed);
  std::vector<MotorSample> out;
  for (auto part : {steady_test(m, p, g), torque_test(m, p, g), stall_rise_test(m, p, g), spinup_test(m, p, g),
                    no_load_test(m, p, g), breakaway_test(m, p, g)}) {
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

inline std::string cell(double v) {
  if (std::isnan(v)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  return buf;
}

inline std::string to_csv(const std::vector<MotorSample>& samples, const std::string& preamble = "") {
  std::string out = preamble;
  out.append(tipcast::models::motor_csv_header()).append("\n");
  for (const auto& s : samples) {
    out.append(tipcast::models::motor_test_name(s.test)).append(",").append(cell(s.t)).append(",");
    out.append(cell(s.voltage)).append(",").append(cell(s.current)).append(",").append(cell(s.speed));
    out.append(",").append(cell(s.torque)).append("\n");
  }
  return out;
}

}  // namespace motor_test_data
