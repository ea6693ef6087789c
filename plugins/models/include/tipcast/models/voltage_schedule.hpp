// The motor input voltage schedule of a run (issue 18): the one description of the
// `voltage`, `step_start`, `step_duration` and `drive` parameters, shared by the simulated
// rig (rig.mflm), which drives the platform with it, and by the predictors (predict.*),
// which know it in advance (Appendix D.16). Declared once here so that both kinds take the
// same names, defaults (the pipelines' args.voltage 2.68 V, args.step_start 1 s,
// args.step_duration 10 s, args.drive step), ranges, units and texts.
//
//   drive: step    `voltage` from `step_start` (included) for `step_duration` (excluded at
//                  the end; a negative duration holds it for ever), 0 V otherwise
//   drive: cycle   the repeating 40 s drive cycle of tipcast/models/drive_cycle.hpp, its
//                  levels multiples of `voltage` (`step_start`, `step_duration` unused)
//
//   voltage_profile  [t0, V0, t1, V1, ...] (s, V) replacing the step when given: 0 V before
//                  t0, each value held to the next point (profile_interpolation: hold) or
//                  linear between points (linear); refused with drive: cycle
//
// Header-only: the rig uses it without linking anything of the models family beyond it.
// A predictor given the same profile as the rig knows the scripted run in advance, as the
// thesis's predictors know their step (D.16); with a measured voltage it can still follow
// it over its horizon (predict.*'s `voltage_lookahead: schedule`).
#pragma once

#include <algorithm>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tipcast/models/drive_cycle.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::models {

/// A piecewise input through (t, V) points: 0 V before the first, each value held to the
/// next point or, `linear`, interpolated between points (the last one held for ever).
inline std::function<double(double)> profile_voltage(std::vector<std::pair<double, double>> points, bool linear) {
  std::stable_sort(points.begin(), points.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return [points = std::move(points), linear](double t) {
    if (points.empty() || t < points.front().first) return 0.0;
    auto it = std::upper_bound(points.begin(), points.end(), t, [](double v, const auto& p) { return v < p.first; });
    const auto& a = *(it - 1);
    if (!linear || it == points.end()) return a.second;
    return a.second + (it->second - a.second) * (t - a.first) / (it->first - a.first);
  };
}

struct VoltageSchedule {
  double voltage = 2.68;         ///< V, the step's (or the cycle's unit) voltage
  double step_start = 1.0;       ///< s
  double step_duration = 10.0;   ///< s; negative: for ever
  std::string drive = "step";    ///< "step" or "cycle"
  std::vector<double> voltage_profile;         ///< [t0, V0, t1, V1, ...] (s, V); empty: the step or cycle
  std::string profile_interpolation = "hold";  ///< "hold" or "linear"

  static void describe(FieldList<VoltageSchedule>& f) {
    f.field(&VoltageSchedule::voltage, "voltage",
            "step input voltage (args.voltage); with drive: cycle, the voltage the cycle's levels are multiples of")
        .unit("V")
        .range(-24, 24);
    f.field(&VoltageSchedule::step_start, "step_start", "when the step starts (args.step_start)").unit("s").min(0);
    f.field(&VoltageSchedule::step_duration, "step_duration",
            "how long the step lasts (args.step_duration; negative: for ever)")
        .unit("s");
    f.field(&VoltageSchedule::drive, "drive",
            "motor input (args.drive): step (voltage from step_start for step_duration) or cycle (the repeating "
            "40 s drive cycle: steps of 0.5 to 1.25 x voltage both ways, stops, reversals)")
        .choices({"step", "cycle"});
    f.field(&VoltageSchedule::voltage_profile, "voltage_profile",
            "scripted input [t0, V0, t1, V1, ...] (s, V) replacing the step when given; 0 V before t0")
        .range(-1e6, 1e6);
    f.field(&VoltageSchedule::profile_interpolation, "profile_interpolation",
            "hold each profile value, or linear between points")
        .choices({"hold", "linear"});
  }

  std::optional<FieldProblem> validate() const {
    if (cycle() && !voltage_profile.empty()) return FieldProblem{"voltage_profile", "cannot be used with drive: cycle"};
    if (voltage_profile.size() % 2 != 0) return FieldProblem{"voltage_profile", "needs (t, V) pairs"};
    return std::nullopt;
  }

  bool cycle() const { return drive == "cycle"; }

  /// The step alone (drive: step) at time t, s since the start of the run.
  double step_at(double t) const {
    return (t >= step_start && (step_duration < 0 || t < step_start + step_duration)) ? voltage : 0.0;
  }

  bool profiled() const { return !voltage_profile.empty(); }

  /// The motor input voltage at time t (s since the start of the run); for many t, take
  /// voltage_function() once.
  double at(double t) const { return voltage_function()(t); }

  /// The motor input voltage as a function of t (s since the start of the run), the choice
  /// of drive made once (for a model run ahead).
  std::function<double(double)> voltage_function() const {
    if (profiled()) {
      std::vector<std::pair<double, double>> points;
      for (std::size_t i = 0; i + 1 < voltage_profile.size(); i += 2) points.emplace_back(voltage_profile[i], voltage_profile[i + 1]);
      return profile_voltage(std::move(points), profile_interpolation == "linear");
    }
    if (cycle()) return [v = voltage](double t) { return drive_cycle_voltage(t, v); };
    return [s = *this](double t) { return s.step_at(t); };
  }
};

}  // namespace tipcast::models
