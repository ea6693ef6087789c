// Parameter values as JSON, for the host (the CLI, the server, the summary): the plugin
// SDK itself does not depend on nlohmann-json.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>

#include "tipcast/sdk/params.hpp"

namespace tipcast {

nlohmann::json param_value_to_json(const ParamValue& value);

/// Reads a JSON value as a parameter of the given schema; returns nothing if the JSON
/// type cannot be such a parameter (the range check is separate).
std::optional<ParamValue> param_value_from_json(const ParamSpec& spec, const nlohmann::json& value);

}  // namespace tipcast
