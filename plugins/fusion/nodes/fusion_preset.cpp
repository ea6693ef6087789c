#include "fusion_preset.hpp"

#include <stdexcept>

#include "tipcast/models/model_preset.hpp"
#include "tipcast/models/param_preset.hpp"

namespace tipcast::fusion {

EkfPreset read_fusion_preset(const std::string& path) {
  EkfPreset preset;
  preset.given = models::read_preset_section(path, "fusion", preset.values, "fusion.ekf");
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
