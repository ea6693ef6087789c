// The physical constants of the thesis models as one table: name, unit, range, meaning
// and where each lives in MflmParams. Node kinds declare their parameters from it, and
// preset files (presets/*.yaml) are read against it, so a constant has one name
// everywhere: in a pipeline's params, in a preset, and in `tipcast plugins`.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "tipcast/models/mflm_model.hpp"

namespace tipcast::models {

enum ConstantGroup : unsigned {
  kMotorGroup = 1u << 0,    ///< motor and load torque (eq. 3.48, Table 4.4, D.11)
  kVehicleGroup = 1u << 1,  ///< wheels and vehicle (eq. 3.24-3.41, Table 5.3)
  kBeamGroup = 1u << 2,     ///< the flexible beam (section 3.5, Table 5.1)
  kPayloadGroup = 1u << 3,  ///< the tip payload
};

struct ModelConstant {
  const char* name;
  const char* section;  ///< preset file section: motor, vehicle, beam, payload
  unsigned group;
  const char* unit;
  double min, max;
  const char* description;
  double& (*field)(MflmParams&);
};

/// Every constant, in the order `tipcast plugins` lists them.
const std::vector<ModelConstant>& model_constants();
const ModelConstant* find_model_constant(const std::string& name);

/// A preset: values by constant name, read from a YAML file with sections
///   motor: {ke: 0.482, ...}  vehicle: {...}  beam: {...}  payload: {payload: 0.0}
/// An unknown section or constant, or a value that is not a number in range, throws
/// std::runtime_error with FILE:LINE:COL.
std::map<std::string, double> load_preset_file(const std::string& path);

/// Finds a preset by name ("thesis" -> thesis.yaml in the preset directories: the
/// source tree's presets/ and <prefix>/share/tipcast/presets beside the binary) or by
/// path (containing '/' or ending in .yaml; relative paths against `base_dir`).
std::string resolve_preset(const std::string& name_or_path, const std::string& base_dir);

}  // namespace tipcast::models
