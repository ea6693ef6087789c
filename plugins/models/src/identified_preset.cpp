#include "tipcast/models/identified_preset.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "tipcast/plugin_registry.hpp"

namespace tipcast::models {

namespace {

/// The shortest text that reads back to the same double.
std::string shortest(double v) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

/// A fitted value to 6 significant digits, for a warning.
std::string brief(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

/// "[0, 1]", "[0.001, inf)" for a spec's range.
std::string range_text(const ParamSpec& spec) {
  std::string text = spec.min ? std::string(1, '[').append(shortest(*spec.min)) : std::string("(-inf");
  text.append(", ").append(spec.max ? shortest(*spec.max) : std::string("inf"));
  return text.append(spec.max ? "]" : ")");
}

}  // namespace

std::vector<PresetReader> identified_preset_readers(const PluginRegistry& registry) {
  // predict.model_based reads the payload section too (its payload, 0 to 1 kg: narrower than
  // model.mflm's); its modal: first mode goes through predict.modal's own descriptions.
  std::vector<PresetReader> readers = {{"payload", "model.mflm", {}},
                                       {"payload", "predict.model_based", {}},
                                       {"modal", "predict.modal", {}},
                                       {"fusion", "fusion.ekf", {}}};
  for (auto& r : readers) {
    const KindInfo* kind = registry.find(r.kind);
    if (!kind) throw std::runtime_error("no node kind '" + r.kind + "' among the plugins: cannot check its preset section '" + r.section + "'");
    NodeSpec spec;
    const auto node = registry.create(*kind, spec);  // declares the parameters; not configured
    r.params = spec.params();
    // `assign` writes into the node, gone at the end of this block, with code of the plugin's
    // library, unloaded with the registry: only the descriptions are kept.
    for (auto& p : r.params) p.assign = nullptr;
  }
  return readers;
}

std::vector<PresetEntry> identified_preset_entries(const std::vector<IdentifiedConstant>& table) {
  std::vector<PresetEntry> entries;
  const auto determined = [&](const std::string& constant) -> const Estimate* {
    const auto row = std::find_if(table.begin(), table.end(), [&](const IdentifiedConstant& r) { return r.name == constant; });
    return row != table.end() && row->value.ok ? &row->value : nullptr;
  };
  const auto add = [&](const char* section, const char* key, const char* constant) {
    if (const Estimate* e = determined(constant)) entries.push_back({section, key, constant, {}, e->value, e->value});
  };
  add("payload", "payload", "payload");
  for (const char* key : {"frequency", "damping", "forcing_gain", "motor_gain", "dead_band", "time_constant", "motor_gain_reverse",
                          "dead_band_reverse"})
    add("modal", key, key);
  add("fusion", "payload", "payload");
  add("fusion", "beam_frequency", "frequency");
  add("fusion", "beam_damping", "damping");
  add("fusion", "accel_bias", "accel_bias");
  if (const Estimate* delay = determined("camera_delay")) {
    const double history = std::max(0.5, delay->value + 0.1);
    entries.push_back({"fusion", "history", "camera_delay", "camera_delay + 0.1 s, at least 0.5 s", history, history});
  }
  return entries;
}

std::vector<std::string> clamp_to_readers(std::vector<PresetEntry>& entries, const std::vector<PresetReader>& readers) {
  std::vector<std::string> warnings;
  for (auto& e : entries) {
    const std::string where = e.section + "." + e.key + ": " +
                              (e.derived.empty() ? "the fitted " + e.constant + " " + brief(e.fitted) : brief(e.fitted) + " (" + e.derived + ")");
    e.value = e.fitted;
    e.clamped = false;
    e.written = std::isfinite(e.fitted);
    bool read = false;
    for (const PresetReader& reader : readers) {  // each reader of the section narrows the value to its range
      if (reader.section != e.section) continue;
      const auto spec = std::find_if(reader.params.begin(), reader.params.end(), [&](const ParamSpec& p) { return p.name == e.key; });
      if (spec == reader.params.end()) continue;
      read = true;
      if (!e.written || !check_param_value(*spec, e.value)) continue;
      const double before = e.value;
      e.value = std::clamp(e.value, spec->min.value_or(-HUGE_VAL), spec->max.value_or(HUGE_VAL));
      if (const auto still = check_param_value(*spec, e.value)) {
        throw std::runtime_error(where + ": " + reader.kind + "'s '" + e.key + "' " + *still);  // not a range: cannot be mended
      }
      e.clamped = true;
      warnings.push_back((before == e.fitted ? where : where + ", " + shortest(before) + " for the readers before it") + " is outside " +
                         reader.kind + "'s range " + range_text(*spec) + ": " + shortest(e.value) + " written");
    }
    if (!read) throw std::runtime_error("no reader of preset section '" + e.section + "' has a parameter '" + e.key + "'");
    if (!e.written) warnings.push_back(where + " is not a number: not written");
  }
  return warnings;
}

std::vector<std::string> clamped_keys(const std::vector<PresetEntry>& entries, const std::string& constant) {
  std::vector<std::string> keys;
  for (const auto& e : entries) {
    if (e.constant == constant && e.clamped) keys.push_back(e.section + "." + e.key);
  }
  return keys;
}

std::string identified_preset_yaml(const std::vector<IdentifiedConstant>& table, const std::vector<PresetEntry>& entries) {
  YAML::Emitter y;
  y << YAML::BeginMap;
  y << YAML::Key << "identified" << YAML::Value << YAML::BeginMap;
  for (const auto& r : table) {
    y << YAML::Key << r.name << YAML::Value << YAML::Flow << YAML::BeginMap;
    if (r.value.ok) {
      y << YAML::Key << "value" << YAML::Value << shortest(r.value.value);
      y << YAML::Key << "std_error" << YAML::Value << shortest(r.value.std_error);
    } else {
      y << YAML::Key << "value" << YAML::Value << YAML::Null;
      y << YAML::Key << "error" << YAML::Value << r.value.error;
    }
    y << YAML::Key << "unit" << YAML::Value << r.unit;
    if (const auto keys = clamped_keys(entries, r.name); !keys.empty()) y << YAML::Key << "clamped" << YAML::Value << keys;
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  std::vector<std::string> sections;
  for (const auto& e : entries) {
    if (e.written && std::find(sections.begin(), sections.end(), e.section) == sections.end()) sections.push_back(e.section);
  }
  for (const auto& section : sections) {
    y << YAML::Key << section << YAML::Value << YAML::BeginMap;
    for (const auto& e : entries) {
      if (e.section == section && e.written) y << YAML::Key << e.key << YAML::Value << shortest(e.value);
    }
    y << YAML::EndMap;
  }
  y << YAML::EndMap;
  return std::string(y.c_str()) + "\n";
}

}  // namespace tipcast::models
