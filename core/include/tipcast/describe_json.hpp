// The one JSON form of a parameter's schema and of a node's counters, shared by the
// `tipcast plugins --json` listing, the run summary (`--summary-json`) and the monitoring
// server's /api/graph (docs/cli.md, docs/recording-format.md, docs/network-api.md). A host
// header: plugins do not use it.
#pragma once

#include <nlohmann/json.hpp>

#include "tipcast/runtime.hpp"
#include "tipcast/sdk/params.hpp"

namespace tipcast {

/// {"name", "type", "default", "min", "max", "choices", "unit", "runtime", "required",
///  "path", "group", "description"}: "min"/"max" are null when unbounded, "path" is true
/// for a file or directory parameter, "group" names the described struct the parameter
/// is a field of ("" for none).
nlohmann::json param_spec_to_json(const ParamSpec& spec);

/// {"kind", "in", "out", "dropped", "rejected_nonfinite", "errors", "wakeups", "mean_ns",
///  "p99_ns", "warnings"}: a node's counters (NodeStats) as the summary and the server
/// report them.
nlohmann::json node_stats_to_json(const NodeStats& stats);

}  // namespace tipcast
