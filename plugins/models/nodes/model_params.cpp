#include "model_params.hpp"

namespace tipcast::models {

void ModelParams::declare(NodeSpec& spec, unsigned groups) {
  spec.param(preset_, "preset", "",
             "constants preset: a name (thesis) or a YAML file; constants set here override it; empty: thesis values");
  const MflmParams thesis;
  for (const ModelConstant& c : model_constants()) {
    if (!(c.group & groups)) continue;
    Entry& e = entries_.emplace_back(Entry{&c, {}});
    MflmParams copy = thesis;
    auto b = spec.param(e.value, c.name, c.field(copy), c.description);
    b.range(c.min, c.max);
    if (*c.unit) b.unit(c.unit);
  }
}

MflmParams ModelParams::resolve(ConfigureContext& ctx) {
  if (!preset_->empty()) {
    std::map<std::string, double> preset;
    try {
      preset = load_preset_file(resolve_preset(preset_, ctx.pipeline_dir()));
    } catch (const std::exception& e) {
      throw ConfigError(e.what(), "preset");
    }
    for (Entry& e : entries_) {
      auto it = preset.find(e.constant->name);
      if (it != preset.end() && !ctx.is_given(e.constant->name)) ctx.set_param(e.constant->name, ParamValue{it->second});
    }
  }
  MflmParams p;
  for (Entry& e : entries_) e.constant->field(p) = e.value;
  return p;
}

}  // namespace tipcast::models
