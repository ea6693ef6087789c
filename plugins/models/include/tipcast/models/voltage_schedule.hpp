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
// Header-only: the rig uses it without linking anything of the models family beyond it.
// There is no cross-field rule (every combination of values in range is a schedule), so
// the struct has no validate(); a node that adds inputs to it (the rig's voltage_profile,
// refused with drive: cycle) checks those in its own struct.
#pragma once

#include <functional>
#include <string>

#include "tipcast/models/drive_cycle.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast::models {

struct VoltageSchedule {
  double voltage = 2.68;         ///< V, the step's (or the cycle's unit) voltage
  double step_start = 1.0;       ///< s
  double step_duration = 10.0;   ///< s; negative: for ever
  std::string drive = "step";    ///< "step" or "cycle"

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
  }

  bool cycle() const { return drive == "cycle"; }

  /// The step alone (drive: step) at time t, s since the start of the run.
  double step_at(double t) const {
    return (t >= step_start && (step_duration < 0 || t < step_start + step_duration)) ? voltage : 0.0;
  }

  /// The motor input voltage at time t (s since the start of the run).
  double at(double t) const { return cycle() ? drive_cycle_voltage(t, voltage) : step_at(t); }

  /// at() as a function of t, the choice of drive made once (for a model run ahead).
  std::function<double(double)> voltage_function() const {
    if (cycle()) return [v = voltage](double t) { return drive_cycle_voltage(t, v); };
    return [s = *this](double t) { return s.step_at(t); };
  }
};

}  // namespace tipcast::models
