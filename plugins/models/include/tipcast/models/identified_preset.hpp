// The preset `tipcast identify rig REC --out FILE` writes (docs/cli.md#identify-rig), checked
// against the parameter descriptions of the kinds that read it before it is written.
//
//   identified:                 the fitted table, every constant: {value, std_error, unit}
//     damping: {value: -0.002, std_error: 0.001, unit: -, clamped: [modal.damping, fusion.beam_damping]}
//   payload:  {payload: ...}    model.mflm's
//   modal:    {frequency: ...}  predict.modal's parameters
//   fusion:   {payload: ...}    fusion.ekf's parameters
//
// A fit may land outside what its reader accepts (a damping below 0, a frequency beyond
// predict.modal's range, a negative payload above the bare beam's frequency): such a
// preset would be refused when the pipeline reading it is configured. So each value is
// checked against its reader's own description (the kind's ParamSpec, from the plugin that
// defines it: the names, types and ranges a pipeline has) and, outside the range, clamped
// to the nearer end with a warning that names the key, the fitted value and the range; the
// table and the preset's `identified` row say `clamped`. A value that is not a finite number is
// not written. For frequency, damping and forcing_gain a 0 means the reader's own prior:
// a fit clamped to 0 hands them back to it.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tipcast/models/rig_identification.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast {
class PluginRegistry;
}

namespace tipcast::models {

/// One row of `tipcast identify rig`'s table.
struct IdentifiedConstant {
  std::string name;  ///< "damping"
  Estimate value;
  std::string unit;  ///< "rad/s", "-"
  std::string what;  ///< a few words for the table
};

/// The kind that reads a preset section, with its parameters' descriptions.
struct PresetReader {
  std::string section;            ///< "modal"
  std::string kind;               ///< "predict.modal"
  std::vector<ParamSpec> params;  ///< the kind's schema (NodeSpec::params)
};

/// The readers of the sections an identified preset writes (payload: model.mflm and
/// predict.model_based, modal: predict.modal, fusion: fusion.ekf), their schemas from
/// `registry`. A section may have several readers; clamp_to_readers narrows a value to each.
/// Throws std::runtime_error when a kind is not in it.
std::vector<PresetReader> identified_preset_readers(const PluginRegistry& registry);

/// One key of a preset section, from a constant of the table.
struct PresetEntry {
  std::string section;   ///< "modal"
  std::string key;       ///< the reader's parameter name: "damping"
  std::string constant;  ///< the table's row it comes from: "damping"
  std::string derived;   ///< how the value follows from the constant when it is not the constant itself
  double value = 0.0;    ///< what is written (after clamp_to_readers, inside the reader's range)
  double fitted = 0.0;   ///< what the identification gave
  bool clamped = false;  ///< value != fitted: the reader's range cut it
  bool written = true;   ///< false: not a finite number, left out
};

/// The keys an identified preset writes, from the table's constants (those determined):
///   payload.payload                       payload
///   modal.frequency, damping, forcing_gain, motor_gain, dead_band, time_constant,
///         motor_gain_reverse, dead_band_reverse   the constants of the same names
///   fusion.payload, beam_frequency, beam_damping, accel_bias   payload, frequency, damping, accel_bias
///   fusion.history                        camera_delay + 0.1 s, at least 0.5 s (fusion.ekf takes
///                                         frames at their capture time: the delay only sets how
///                                         late one may arrive and still be applied)
/// Their `value` is the fitted one: clamp_to_readers checks it.
std::vector<PresetEntry> identified_preset_entries(const std::vector<IdentifiedConstant>& table);

/// Checks every entry against its reader's description of section.key (check_param_value)
/// and clamps one out of range into [min, max]. Returns a warning line per entry changed:
/// "modal.damping: the fitted damping -0.002 is outside predict.modal's range [0, 1]: 0 written"
/// ("fusion.history: 10.05 (camera_delay + 0.1 s, at least 0.5 s) is outside ..." for a derived one).
/// Throws std::runtime_error for a section without reader or a key its reader does not have.
std::vector<std::string> clamp_to_readers(std::vector<PresetEntry>& entries, const std::vector<PresetReader>& readers);

/// The preset file's YAML: `identified` (every constant; the clamped ones with
/// `clamped: [section.key, ...]`), then each section of `entries` in their order, with its
/// written keys.
std::string identified_preset_yaml(const std::vector<IdentifiedConstant>& table, const std::vector<PresetEntry>& entries);

/// "section.key" of the entries that `constant` gives and that were clamped, in order.
std::vector<std::string> clamped_keys(const std::vector<PresetEntry>& entries, const std::string& constant);

}  // namespace tipcast::models
