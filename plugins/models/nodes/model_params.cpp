#include "model_params.hpp"

namespace tipcast::models {

std::optional<ModelPreset> load_preset(ConfigureContext& ctx, const PresetParams& p) {
  if (p.preset.empty()) return std::nullopt;
  try {
    return load_preset_file(resolve_preset(p.preset, ctx.pipeline_dir()));
  } catch (const std::exception& e) {
    throw ConfigError(e.what(), "preset");
  }
}

}  // namespace tipcast::models
