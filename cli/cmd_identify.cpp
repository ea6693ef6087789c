// tipcast identify motor FILE.csv [--json]: the DC motor constants of the thesis's Table 4.4
// (sections 3.7.1-3.7.5, 4.4.1) estimated from test data by least squares.
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "identify_rig.hpp"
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

// tipcast identify rig REC [--out PRESET.yaml]: the beam's first mode, the platform's
// response to voltage both ways, the camera delay and the accelerometer bias from a
// recording (models/rig_identification.hpp fits; this reads the recording).
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "tipcast/loader.hpp"
#include "tipcast/models/identified_preset.hpp"
#include "tipcast/models/rig_identification.hpp"
#include "tipcast/recording.hpp"
#include "tipcast/vision/led_tracker.hpp"

namespace tipcast::cli {

namespace {

/// A recording that cannot be used: exit 2 with the message.
struct RecordingProblem : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const RecordedTopic& find_topic(const RecordingMeta& meta, const std::string& dir, const std::string& name,
                                MessageType type, const char* what) {
  for (const auto& t : meta.topics) {
    if (t.topic != name) continue;
    if (t.type != type) {
      throw RecordingProblem((std::filesystem::path(dir) / "meta.yaml").string() + ": topic '" + name + "' (" + what +
                             ") is " + std::string(message_type_name(t.type)) + ", expected " +
                             std::string(message_type_name(type)));
    }
    return t;
  }
  std::string recorded;
  for (const auto& t : meta.topics) recorded.append(recorded.empty() ? "" : ", ").append(t.topic);
  throw RecordingProblem((std::filesystem::path(dir) / "meta.yaml").string() + ": no topic '" + name + "' (" + what +
                         ") in the recording (recorded: " + (recorded.empty() ? "none" : recorded) + ")");
}

/// Every message of a topic, in file order (a malformed row throws FILE:LINE).
template <class F>
std::size_t read_topic(const std::string& dir, const RecordedTopic& topic, F&& each) {
  RecordingTopicReader reader(dir, topic);
  std::size_t n = 0;
  while (auto msg = reader.next()) {
    each(*msg);
    ++n;
  }
  if (!reader.truncation_warning().empty()) std::fprintf(stderr, "tipcast identify rig: warning: %s\n", reader.truncation_warning().c_str());
  return n;
}

using Row = models::IdentifiedConstant;

}  // namespace

std::string identify_rig_help() {
  return R"(REC is a recording directory (docs/recording-format.md) with the rig's camera (image topic:
the tip LED is tracked in its frames, t_avail - t is the camera delay), encoder (count),
voltage (scalar) and accelerometer (vector3, raw volts) topics. The recording must drive the
platform forward and backward (e.g. --set rig.drive=cycle, or a voltage_profile) and start at
rest; 20 s are enough.

Fitted (models/rig_identification.hpp; standard errors s^2 (J^T J)^-1 widened for the residuals'
autocorrelation: the data's precision, not what the models leave out):
  platform  v' = (K u - v) / tau - c sgn v (K, tau, dead band db = c tau / K) per direction, by
            Levenberg-Marquardt of the simulated speed to the encoder's (+-10 ms difference)
  beam      w'' + 2 zeta omega w' + omega^2 w = g a (eq. 3.128), a the platform's acceleration,
            by a grid over omega and zeta and Levenberg-Marquardt of the simulated response to
            the camera's deflections; the payload D.12's table gives for omega
  camera    delay = mean of t_avail - t
  accel     x bias while the encoder shows the platform at rest (the beam's leftover vibration
            regressed out)
--out writes a preset (sections identified, payload, modal, fusion) that model.mflm, fusion.ekf
and predict.modal read with `preset: FILE` (docs/cli.md#identify-rig lists the keys). Each value
is checked against its reader's parameter range first: one outside it is clamped into it, with a
warning and `clamped` in the table, the JSON and the preset's `identified` section.
Exit status: 0 every constant determined, 1 some could not be (the others are printed and
written), 2 a missing or malformed recording, or a topic it lacks.)";
}

int identify_rig_command(const IdentifyRigArgs& args) {
  namespace fs = std::filesystem;
  const auto progress = [&](const char* text) {
    if (!args.quiet) std::fprintf(stderr, "tipcast identify rig: %s\n", text);
  };
  std::vector<double> tu, u, te, pos, frame_t, frame_avail, tc, wc, ta, ax;
  try {
    if (!fs::is_directory(args.dir)) throw RecordingProblem(args.dir + ": no such recording directory");
    if (!fs::exists(fs::path(args.dir) / "meta.yaml")) {
      throw RecordingProblem(args.dir + ": not a recording (no meta.yaml)");
    }
    const RecordingMeta meta = read_recording_meta(args.dir);
    const auto& voltage = find_topic(meta, args.dir, args.voltage, MessageType::scalar, "voltage");
    const auto& encoder = find_topic(meta, args.dir, args.encoder, MessageType::count, "encoder");
    const auto& camera = find_topic(meta, args.dir, args.camera, MessageType::image, "camera");
    const auto& accel = find_topic(meta, args.dir, args.accel, MessageType::vector3, "accelerometer");
    const RecordedTopic* deflection =
        args.deflection.empty() ? nullptr : &find_topic(meta, args.dir, args.deflection, MessageType::scalar, "deflection");
    progress("reading the voltage, encoder and accelerometer");
    read_topic(args.dir, voltage, [&](const Message& m) {
      tu.push_back(time_to_seconds(m.t));
      u.push_back(m.as<Scalar>().value);
    });
    const double metres_per_count = 2.0 * std::numbers::pi * args.wheel_radius / args.counts_per_rev;
    read_topic(args.dir, encoder, [&](const Message& m) {
      te.push_back(time_to_seconds(m.t));
      pos.push_back(static_cast<double>(m.as<Count>().count) * metres_per_count);
    });
    const signal::AccelCalibration calibration;
    read_topic(args.dir, accel, [&](const Message& m) {
      ta.push_back(time_to_seconds(m.t));
      ax.push_back(calibration.to_accel(0, m.as<Vector3>().x));
    });
    progress(deflection ? "reading the camera frames' times and the deflections"
                        : "tracking the tip LED in the camera frames");
    vision::LedTracker tracker;
    std::size_t missed = 0;
    read_topic(args.dir, camera, [&](const Message& m) {
      frame_t.push_back(time_to_seconds(m.t));
      frame_avail.push_back(time_to_seconds(m.t_avail));
      if (deflection) return;
      const vision::LedFix fix = tracker.track(m.as<Image>().mat(), frame_t.back());
      if (fix.status != vision::LedStatus::found) {
        ++missed;
        return;
      }
      tc.push_back(frame_t.back());
      wc.push_back((args.x_rest - fix.column) / args.px_per_m);
    });
    if (missed) std::fprintf(stderr, "tipcast identify rig: warning: %zu of %zu frames without the LED\n", missed, frame_t.size());
    if (deflection) {
      read_topic(args.dir, *deflection, [&](const Message& m) {
        tc.push_back(time_to_seconds(m.t));
        wc.push_back(m.as<Scalar>().value);
      });
    }
    if (tu.size() < 2) throw RecordingProblem(args.dir + ": topic '" + args.voltage + "' holds fewer than 2 samples");
    if (te.size() < 2) throw RecordingProblem(args.dir + ": topic '" + args.encoder + "' holds fewer than 2 samples");
    if (frame_t.size() < 2) throw RecordingProblem(args.dir + ": topic '" + args.camera + "' holds fewer than 2 frames");
    if (ta.size() < 2) throw RecordingProblem(args.dir + ": topic '" + args.accel + "' holds fewer than 2 samples");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tipcast identify rig: error: %s\n", e.what());
    return kExitBadConfig;
  }
  // The platform on the encoder's times: the voltage held, the speed by a +-10 ms difference.
  std::vector<double> ue(te.size());
  for (std::size_t i = 0, k = 0; i < te.size(); ++i) {
    while (k + 1 < tu.size() && tu[k + 1] <= te[i]) ++k;
    ue[i] = te[i] < tu[0] ? 0.0 : u[k];
  }
  const double dt = (te.back() - te.front()) / static_cast<double>(te.size() - 1);
  const auto samples_in = [&](double seconds) { return static_cast<std::size_t>(std::max(1.0, std::round(seconds / dt))); };
  const std::vector<double> v = models::central_difference(te, pos, samples_in(0.01));
  progress("fitting the platform's response to voltage");
  const models::PlatformFit platform = models::fit_platform(te, ue, v);
  progress("fitting the beam's first mode to the camera");
  const models::BeamFit beam = models::fit_beam(te, v, tc, wc);
  const models::DelayEstimate delay = models::camera_delay(frame_t, frame_avail);

  // The accelerometer at rest: the encoder still over +-50 ms; the beam model's w, w' there.
  models::Estimate bias;
  if (beam.ok) {
    std::vector<double> w, wr;
    models::simulate_beam(te, v, beam.omega.value, beam.zeta.value, beam.forcing_gain.value, w, &wr);
    const std::vector<double> still = models::central_difference(te, pos, samples_in(0.05));
    std::vector<double> wa(ta.size()), wra(ta.size());
    std::vector<bool> rest(ta.size());
    for (std::size_t i = 0, k = 0; i < ta.size(); ++i) {
      while (k + 2 < te.size() && te[k + 1] < ta[i]) ++k;
      const double a = std::clamp((ta[i] - te[k]) / (te[k + 1] - te[k]), 0.0, 1.0);
      wa[i] = w[k] + (w[k + 1] - w[k]) * a;
      wra[i] = wr[k] + (wr[k + 1] - wr[k]) * a;
      rest[i] = ta[i] >= te.front() && ta[i] <= te.back() && still[k] == 0.0 && still[k + 1] == 0.0;
    }
    bias = models::accel_bias_at_rest(ta, ax, wa, wra, rest);
  } else {
    bias.error = "needs the beam fit";
  }
  const models::Estimate payload = models::payload_from_d12(beam.omega);

  models::Estimate frequency_hz = beam.omega;
  frequency_hz.value /= 2.0 * std::numbers::pi;
  frequency_hz.std_error /= 2.0 * std::numbers::pi;
  if (!beam.ok) {
    for (models::Estimate* e : {&frequency_hz}) e->error = beam.error;
  }
  const auto beam_value = [&](const models::Estimate& e) {
    models::Estimate out = e;
    if (!beam.ok) out.error = "beam fit: " + beam.error;
    return out;
  };
  const auto platform_value = [&](const models::Estimate& e) {
    models::Estimate out = e;
    if (!platform.ok) out.error = "platform fit: " + platform.error;
    return out;
  };
  const std::vector<Row> rows = {
      {"frequency", beam_value(beam.omega), "rad/s", "beam's first mode, undamped"},
      {"frequency_hz", beam_value(frequency_hz), "Hz", "the same in Hz"},
      {"damping", beam_value(beam.zeta), "-", "damping ratio zeta"},
      {"forcing_gain", beam_value(beam.forcing_gain), "-", "g of w'' + 2 zeta omega w' + omega^2 w = g a"},
      {"payload", beam_value(payload), "kg", "D.12's payload for the frequency"},
      {"camera_offset", beam_value(beam.offset), "m", "camera deflection at rest"},
      {"motor_gain", platform_value(platform.forward.gain), "m/s/V", "forward speed per volt above the dead band"},
      {"time_constant", platform_value(platform.forward.time_constant), "s", "forward time constant"},
      {"dead_band", platform_value(platform.forward.dead_band), "V", "forward dead band"},
      {"coulomb_friction", platform_value(platform.forward.coulomb), "m/s^2", "forward Coulomb deceleration K db / tau"},
      {"motor_gain_reverse", platform_value(platform.backward.gain), "m/s/V", "backward speed per volt above the dead band"},
      {"time_constant_reverse", platform_value(platform.backward.time_constant), "s", "backward time constant"},
      {"dead_band_reverse", platform_value(platform.backward.dead_band), "V", "backward dead band"},
      {"coulomb_friction_reverse", platform_value(platform.backward.coulomb), "m/s^2", "backward Coulomb deceleration"},
      {"camera_delay", delay.delay, "s", "mean t_avail - t of the frames"},
      {"accel_bias", bias, "m/s^2", "accelerometer x at rest (Table 4.2 calibration)"},
  };
  std::size_t failed = 0;
  for (const auto& r : rows) failed += r.value.ok ? 0 : 1;

  // The preset's keys (docs/cli.md#identify-rig), checked against their readers' own
  // descriptions (identified_preset.hpp) before anything is printed or written: a value out
  // of a reader's range is clamped into it, with a warning and a `clamped` mark.
  std::vector<models::PresetEntry> entries;
  if (!args.out.empty()) {
    entries = models::identified_preset_entries(rows);
    try {
      for (const auto& warning : models::clamp_to_readers(entries, models::identified_preset_readers(*load_default_plugins())))
        std::fprintf(stderr, "tipcast identify rig: warning: %s\n", warning.c_str());
    } catch (const PluginLoadFailed& e) {
      for (const auto& r : e.reasons()) std::fprintf(stderr, "tipcast identify rig: error: %s\n", r.c_str());
      std::fprintf(stderr, "tipcast identify rig: error: the preset's values cannot be checked against its readers without the plugins\n");
      return kExitBadConfig;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tipcast identify rig: error: %s\n", e.what());
      return kExitBadConfig;
    }
  }
  const auto clamped_text = [&](const Row& r) {
    std::string text;
    for (const auto& key : models::clamped_keys(entries, r.name)) text += (text.empty() ? " [clamped: " : ", ") + key;
    return text.empty() ? text : text + "]";
  };

  if (args.json) {
    nlohmann::json constants = nlohmann::json::array();
    for (const auto& r : rows) {
      constants.push_back({{"name", r.name},
                           {"value", r.value.ok ? number_or_null(r.value.value) : nlohmann::json()},
                           {"std_error", r.value.ok ? number_or_null(r.value.std_error) : nlohmann::json()},
                           {"unit", r.unit},
                           {"error", r.value.ok ? nlohmann::json() : nlohmann::json(r.value.error)},
                           {"clamped", models::clamped_keys(entries, r.name)}});
    }
    const nlohmann::json out = {{"recording", args.dir},
                                {"constants", constants},
                                {"beam", {{"residual_rms_m", beam.residual_rms}, {"r_squared", beam.r_squared}, {"samples", beam.samples}}},
                                {"platform", {{"residual_rms_m_per_s", platform.residual_rms}, {"samples", platform.samples}}},
                                {"camera", {{"frames", delay.frames}, {"delay_spread_s", delay.spread}}}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("Rig constants from %s\n\n", args.dir.c_str());
    std::printf("%-26s %-14s %-12s %-7s %s\n", "name", "value", "std error", "unit", "what");
    for (const auto& r : rows) {
      std::printf("%-26s %-14s %-12s %-7s %s%s\n", r.name.c_str(),
                  r.value.ok ? fixed(r.value.value, "%.5g").c_str() : "not determined", r.value.ok ? fixed(r.value.std_error, "%.2g").c_str() : "-",
                  r.unit.c_str(), r.what.c_str(), clamped_text(r).c_str());
    }
    std::printf("\nbeam fit: %zu camera deflections, residual rms %s mm, R^2 %s\n", beam.samples,
                fixed(beam.residual_rms * 1e3, "%.3g").c_str(), fixed(beam.r_squared, "%.4f").c_str());
    std::printf("platform fit: %zu speed samples, residual rms %s mm/s; camera: %zu frames, delay spread %s ms\n",
                platform.samples, fixed(platform.residual_rms * 1e3, "%.3g").c_str(), delay.frames,
                fixed(delay.spread * 1e3, "%.3g").c_str());
    if (failed) {
      std::printf("\nnot determined:\n");
      for (const auto& r : rows) {
        if (!r.value.ok) std::printf("  %s: %s\n", r.name.c_str(), r.value.error.c_str());
      }
    }
  }

  if (!args.out.empty()) {
    std::ofstream file(args.out);
    file << "# tipcast identify rig " << args.dir << " (docs/cli.md#identify): model.mflm, fusion.ekf and\n"
         << "# predict.modal read their sections with `preset: " << fs::path(args.out).filename().string() << "`.\n"
         << models::identified_preset_yaml(rows, entries);
    if (!file) {
      std::fprintf(stderr, "tipcast identify rig: error: %s: cannot write the preset\n", args.out.c_str());
      return kExitRunFailed;
    }
    progress(("preset written to " + args.out).c_str());
  }
  if (failed) {
    std::fprintf(stderr, "tipcast identify rig: error: %zu of %zu constants could not be determined:", failed, rows.size());
    for (const auto& r : rows) {
      if (!r.value.ok) std::fprintf(stderr, " %s", r.name.c_str());
    }
    std::fprintf(stderr, "\n");
    return kExitRunFailed;
  }
  return kExitOk;
}

}  // namespace tipcast::cli
