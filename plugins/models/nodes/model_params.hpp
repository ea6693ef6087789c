// The `preset` parameter of the model nodes: a preset file (tipcast/models/model_preset.hpp)
// fills, at configure time, every constant the pipeline did not set; the pipeline's own
// values win. The constants themselves are the parts of MflmParams, which each node
// declares with spec.params.
#pragma once

#include <optional>
#include <string>

#include "tipcast/models/model_preset.hpp"
#include "tipcast/sdk/node.hpp"

namespace tipcast::models {

struct PresetParams {
  std::string preset;  ///< a name (thesis) or a YAML file; empty: none

  static void describe(FieldList<PresetParams>& f) {
    f.field(&PresetParams::preset, "preset",
            "constants preset: a name (thesis) or a YAML file; constants set here override it; empty: thesis values");
  }
};

/// The preset `p` names, or nothing when it names none. Throws ConfigError naming
/// `preset` for a missing or bad preset file.
std::optional<ModelPreset> load_preset(ConfigureContext& ctx, const PresetParams& p);

/// Sets every field of the part S that the preset gives and the pipeline did not, as if
/// the pipeline had (ConfigureContext::set_param: checked, assigned to the node's part,
/// shown in the run's values).
template <DescribedParams S>
void fill_unset(ConfigureContext& ctx, const ModelPreset& preset) {
  for (const auto& f : fields_of<S>().fields()) {
    const std::string& name = f.spec.name;
    if (preset.gives(name) && !ctx.is_given(name)) ctx.set_param(name, fields_of<MflmParams>().find(name)->get(preset.values));
  }
}

/// Holds the last input value and its time, so a model advances with a zero-order hold:
/// each new sample first advances the model over the gap at the previous value.
struct HeldInput {
  bool started = false;
  Time t = 0;
  double value = 0.0;
  bool warned = false;  ///< a sample out of order was warned about
};

}  // namespace tipcast::models
