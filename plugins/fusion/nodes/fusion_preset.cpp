#include "fusion_preset.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <iterator>
#include <stdexcept>

#include "tipcast/models/model_preset.hpp"
#include "tipcast/models/param_preset.hpp"

namespace tipcast::fusion {

namespace {
/// The sections of an identified preset; fusion.ekf reads `fusion`, the others are other kinds'.
constexpr const char* kPresetSections[] = {"identified", "motor", "vehicle", "beam", "payload", "modal", "fusion", "rig"};
}  // namespace

EkfPreset read_fusion_preset(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot read the preset file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(models::yaml_location(path, e.mark) + e.msg);
  }
  if (!root.IsMap()) throw std::runtime_error(models::yaml_location(path, root.Mark()) + "a preset is a map of sections (fusion, ...)");
  EkfPreset preset;
  for (const auto& entry : root) {
    const std::string name = entry.first.IsScalar() ? entry.first.Scalar() : std::string();
    if (std::find(std::begin(kPresetSections), std::end(kPresetSections), name) == std::end(kPresetSections)) {
      throw std::runtime_error(models::yaml_location(path, entry.first.Mark()) + "unknown section '" + name +
                               "' (expected identified, motor, vehicle, beam, payload, modal, fusion or rig)");
    }
    if (name != "fusion") continue;
    const models::YamlSource source{path, "parameter", "in section 'fusion' (fusion.ekf's parameters)"};
    const auto not_preset = [](const ParamSpec& spec) { return spec.name != "preset"; };
    for (auto& key : models::read_fields(entry.second, source, preset.values, not_preset)) preset.given.push_back(std::move(key));
  }
  return preset;
}

void fill_from_fusion_preset(ConfigureContext& ctx, const std::string& preset) {
  try {
    const EkfPreset read = read_fusion_preset(models::resolve_preset(preset, ctx.pipeline_dir()));
    for (const auto& name : read.given) {
      if (!ctx.is_given(name)) ctx.set_param(name, fields_of<EkfPresetFields>().find(name)->get(read.values));
    }
  } catch (const ConfigError&) {
    throw;
  } catch (const std::exception& e) {
    throw ConfigError(e.what(), "preset");
  }
}

}  // namespace tipcast::fusion
