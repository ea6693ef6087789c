// tipcast identify motor FILE.csv [--json]: the DC motor constants of the thesis's Table 4.4
// (sections 3.7.1-3.7.5, 4.4.1) estimated from test data by least squares.
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "tipcast/models/motor_identification.hpp"
#include "tipcast/signal/accel_calibration.hpp"

namespace tipcast::cli {

namespace {

std::string fixed(double v, const char* format) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

std::string identify_motor_help() {
  return R"(CSV columns: test,t,voltage,current,speed,torque
(a header row naming them, any order; SI units; cells a test does not need may be empty)
  test      steady | torque | stall_rise | spinup | no_load | breakaway
  t         time, s (stall_rise, spinup, breakaway: one record per test, in time order)
  voltage   motor voltage, V
  current   armature current, A
  speed     motor shaft speed, rad/s
  torque    load torque at the motor shaft, N m
Blank lines and lines starting with '#' are skipped.

Tests (thesis 3.7.1-3.7.5), the cells they need and what they give:
  steady      voltage,current,speed  k_e, R: V = R I + k_e w at steady states; include
                                     locked-rotor (speed 0) or loaded samples
  torque      current,torque         k_i and offset: torque = k_i I + offset, several loads
  stall_rise  t,voltage,current      L: current rise, rotor locked, voltage step at the first row
                                     (fit of V/R (1 - exp(-R t/L)); initial slope without R)
  spinup      t,current,speed        J: rotor released at the first row (needs k_i; friction
                                     from no_load is subtracted when identified)
  no_load     current,speed          v, T_c: k_i I = v w + T_c at no-load steady states (needs k_i)
  breakaway   t,current              T_static = k_i I_peak and the decay time of the current
                                     after the peak, for a step just above breakaway (needs k_i
                                     for T_static)

Exit status: 0 every constant the data has a test for was estimated, 1 some could not be
(the others are still printed, with the reason for each), 2 unreadable or malformed file.
Example: tipcast identify motor pipelines/data/motor_identification_example.csv)";
}

int identify_motor_command(const std::string& file, bool json) {
  models::MotorData data;
  try {
    data = models::read_motor_csv(file);
  } catch (const models::MotorDataError& e) {
    std::fprintf(stderr, "tipcast: error: %s\n", e.what());
    return kExitBadConfig;
  }
  if (data.samples.empty()) {
    std::fprintf(stderr, "tipcast: error: %s: no data rows, nothing to identify\n", file.c_str());
    return kExitRunFailed;
  }
  const models::MotorIdentification result = models::identify_motor(data);
  std::size_t failed = 0;
  for (const auto& c : result.constants) failed += c.ok() ? 0 : 1;

  if (json) {
    nlohmann::json tests = nlohmann::json::object(), constants = nlohmann::json::array();
    for (models::MotorTest t : models::kMotorTests) {
      if (data.count(t)) tests[std::string(models::motor_test_name(t))] = data.count(t);
    }
    for (const auto& c : result.constants) {
      constants.push_back({{"symbol", c.symbol},
                           {"name", c.name},
                           {"value", number_or_null(c.value)},
                           {"unit", c.unit},
                           {"std_error", number_or_null(c.std_error)},
                           {"residual_rms", number_or_null(c.residual_rms)},
                           {"residual_unit", c.residual_unit},
                           {"samples", c.samples},
                           {"test", std::string(models::motor_test_name(c.test))},
                           {"method", c.method},
                           {"error", c.ok() ? nlohmann::json() : nlohmann::json(c.error)}});
    }
    const nlohmann::json out = {{"file", file},
                                {"rows", data.samples.size()},
                                {"tests", tests},
                                {"complete", result.complete()},
                                {"constants", constants}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::string tests;
    for (models::MotorTest t : models::kMotorTests) {
      if (!data.count(t)) continue;
      tests.append(tests.empty() ? "" : ", ").append(models::motor_test_name(t)).append(" ");
      tests.append(std::to_string(data.count(t)));
    }
    std::printf("DC motor constants from %s (%zu rows: %s)\n\n", file.c_str(), data.samples.size(), tests.c_str());
    std::printf("%-30s %-11s %-14s %-10s %-10s %-16s %-8s %s\n", "parameter", "symbol", "value", "unit", "std error",
                "residual rms", "samples", "test");
    for (const auto& c : result.constants) {
      std::string residual = fixed(c.residual_rms, "%.2g");
      if (std::isfinite(c.residual_rms)) residual.append(" ").append(c.residual_unit);
      std::printf("%-30s %-11s %-14s %-10s %-10s %-16s %-8zu %s\n", c.name.c_str(), c.symbol.c_str(),
                  c.ok() ? fixed(c.value, "%.4g").c_str() : "not determined", c.unit.c_str(),
                  fixed(c.std_error, "%.2g").c_str(), residual.c_str(), c.samples,
                  std::string(models::motor_test_name(c.test)).c_str());
    }
    if (failed) {
      std::printf("\nnot determined:\n");
      for (const auto& c : result.constants) {
        if (!c.ok()) std::printf("  %s (%s): %s\n", c.symbol.c_str(), c.name.c_str(), c.error.c_str());
      }
    }
  }
  if (failed) {
    std::fprintf(stderr, "tipcast: error: %zu of %zu constants could not be determined:", failed,
                 result.constants.size());
    for (const auto& c : result.constants) {
      if (!c.ok()) std::fprintf(stderr, " %s", c.symbol.c_str());
    }
    std::fprintf(stderr, "\n");
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace tipcast::cli

// tipcast identify accel FILE.csv [--json]: the accelerometer's offsets and gains (thesis
// eq. 3.7-3.8, Table 4.2) from static captures with each axis facing towards and against
// gravity, and the captures' mean accelerations with them (Table 4.3).
namespace tipcast::cli {

std::string identify_accel_help() {
  return R"(CSV columns: face,x,y,z
(a header row naming them, any order; extra columns such as t are ignored; one row per sample)
  face    the capture's orientation: x_towards, x_against, y_towards, y_against, z_towards,
          z_against (towards: that axis faces the direction of gravity, down, and reads +g)
  x,y,z   the three output voltages, V
Blank lines and lines starting with '#' are skipped.

Per axis i (eq. 3.7-3.8): max = mean V_i of the i_towards rows, min = mean V_i of the
i_against rows, offset = (max + min) / 2, gain = max - offset (V per g). The second table
gives each capture's mean acceleration by eq. 3.1 with the identified values (Table 4.3).
Exit status: 0 all three axes identified, 1 some could not be (their captures missing or
reversed; the others are still printed), 2 unreadable or malformed file.
Use the result as signal.accel_calibration's offset_x.. and gain_x.. parameters.)";
}

int identify_accel_command(const std::string& file, bool json) {
  std::vector<signal::CaptureSample> samples;
  try {
    samples = signal::read_calibration_csv(file);
  } catch (const signal::CalibrationDataError& e) {
    std::fprintf(stderr, "tipcast: error: %s\n", e.what());
    return kExitBadConfig;
  }
  if (samples.empty()) {
    std::fprintf(stderr, "tipcast: error: %s: no data rows, nothing to identify\n", file.c_str());
    return kExitRunFailed;
  }
  const signal::AccelIdentification r = signal::identify_accel(samples);
  const char* axes[] = {"x", "y", "z"};
  if (json) {
    nlohmann::json out = {{"file", file}, {"rows", samples.size()}, {"complete", r.complete()}};
    nlohmann::json ax = nlohmann::json::object();
    for (int i = 0; i < 3; ++i) {
      const auto& a = r.axes[i];
      ax[axes[i]] = {{"ok", a.ok},
                     {"max_v", a.samples_towards ? nlohmann::json(a.max_v) : nlohmann::json()},
                     {"min_v", a.samples_against ? nlohmann::json(a.min_v) : nlohmann::json()},
                     {"offset_v", a.ok ? nlohmann::json(a.offset) : nlohmann::json()},
                     {"gain_v_per_g", a.ok ? nlohmann::json(a.gain) : nlohmann::json()},
                     {"samples_towards", a.samples_towards},
                     {"samples_against", a.samples_against},
                     {"error", a.ok ? nlohmann::json() : nlohmann::json(a.error)}};
    }
    out["axes"] = ax;
    nlohmann::json checks = nlohmann::json::array();
    for (const auto& c : r.checks) {
      checks.push_back({{"face", signal::face_name(c.face)},
                        {"samples", c.samples},
                        {"x", c.accel[0]},
                        {"y", c.accel[1]},
                        {"z", c.accel[2]}});
    }
    out["checks"] = checks;
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    auto cell = [](bool have, double v, const char* format) { return have ? fixed(v, format) : std::string("-"); };
    std::printf("Accelerometer calibration from %s (%zu rows)\n\n", file.c_str(), samples.size());
    std::printf("Maximum and minimum stationary voltage (Table 4.2; eq. 3.7, 3.8)\n");
    std::printf("%-28s %-10s %-10s %-10s\n", "axis", "X (V)", "Y (V)", "Z (V)");
    std::string row[4];
    const char* names[] = {"Maximum (Max)", "Minimum (Min)", "Constant offset (Offset)", "Acceleration gain (gain)"};
    for (int k = 0; k < 4; ++k) {
      std::printf("%-28s", names[k]);
      for (int i = 0; i < 3; ++i) {
        const auto& a = r.axes[i];
        const double v[] = {a.max_v, a.min_v, a.offset, a.gain};
        const bool have[] = {a.samples_towards > 0, a.samples_against > 0, a.ok, a.ok};
        std::printf(" %-10s", cell(have[k], v[k], "%.5g").c_str());
      }
      std::printf("\n");
    }
    std::printf("\nCalculated accelerations (Table 4.3; eq. 3.1 with the values above)\n");
    std::printf("%-30s %-12s %-12s %-12s %s\n", "capture", "x (m/s^2)", "y (m/s^2)", "z (m/s^2)", "samples");
    for (const auto& c : r.checks) {
      const std::string what = std::string(1, static_cast<char>('X' + c.face.axis))
                                   .append(c.face.towards ? "-axis face towards gravity" : "-axis face opposing gravity");
      std::printf("%-30s %-12s %-12s %-12s %zu\n", what.c_str(), fixed(c.accel[0], "%.4g").c_str(),
                  fixed(c.accel[1], "%.4g").c_str(), fixed(c.accel[2], "%.4g").c_str(), c.samples);
    }
    if (!r.complete()) {
      std::printf("\nnot determined:\n");
      for (int i = 0; i < 3; ++i) {
        if (!r.axes[i].ok) std::printf("  %s: %s\n", axes[i], r.axes[i].error.c_str());
      }
    }
  }
  if (!r.complete()) {
    std::fprintf(stderr, "tipcast: error: not every axis could be calibrated:");
    for (int i = 0; i < 3; ++i) {
      if (!r.axes[i].ok) std::fprintf(stderr, " %s", axes[i]);
    }
    std::fprintf(stderr, "\n");
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace tipcast::cli
