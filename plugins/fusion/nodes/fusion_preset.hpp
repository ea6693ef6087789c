// fusion.ekf's `preset: FILE` (issue 19): the `fusion:` section of an identified preset
// (`tipcast identify rig --out FILE`) gives values to the node's parameters by their names
// (TipEkfParams' and EkfNodeParams', read through their descriptions: the names, types and
// ranges a pipeline has), and configure() sets those the pipeline did not give.
//
//   identified: {...}          the fitted table: read by nobody
//   motor:, vehicle:, beam:,   other kinds' sections (model.mflm, predict.modal, rig.mflm):
//   payload:, modal:, rig:     skipped
//   fusion:                    this node's:
//     accel_bias: 0.021          m/s^2
//     beam_frequency: 15.2       rad/s
//     beam_damping: 0.012
//     payload: 0.01              kg
//
// Any other section, an unknown key, a value of the wrong type or out of range is an error
// naming FILE:LINE:COL and the key.
#pragma once

#include <string>
#include <vector>

#include "fusion_node_params.hpp"
#include "tipcast/fusion/tip_ekf.hpp"
#include "tipcast/sdk/node.hpp"

namespace tipcast::fusion {

/// What a preset's `fusion:` section may set: the filter's and the node's parameters (not
/// `preset` itself).
struct EkfPresetFields {
  TipEkfParams filter;
  EkfNodeParams node;

  static void describe(FieldList<EkfPresetFields>& f) {
    f.fields_of(&EkfPresetFields::filter);
    f.fields_of(&EkfPresetFields::node);
  }
};

/// A preset file's `fusion:` section read: its values and the names it gives, in order.
struct EkfPreset {
  EkfPresetFields values;
  std::vector<std::string> given;
};

/// Reads `path`'s `fusion:` section. Throws std::runtime_error "FILE:LINE:COL: ..." for an
/// unreadable file, an unknown section, or a key, type or value fusion.ekf refuses.
EkfPreset read_fusion_preset(const std::string& path);

/// Sets each parameter the preset `preset` (a path, relative to the pipeline's folder)
/// gives and the pipeline did not (ConfigureContext::is_given / set_param). Throws
/// ConfigError naming `preset`.
void fill_from_fusion_preset(ConfigureContext& ctx, const std::string& preset);

}  // namespace tipcast::fusion
