// The run summary (`--summary-json FILE`, docs/recording-format.md#run-summary).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "tipcast/runtime.hpp"

namespace tipcast {

/// {"pipeline", "sim_duration_s", "wall_s", "realtime_factor", "nodes": {...}, "metrics": {...}}
/// plus "ok", "error", "interrupted", "max_lateness_s", "mean_lateness_s", "late_events",
/// "busiest_node", "busiest_share", "warnings" (every node's Context::warn() calls) and
/// "skipped_faults" (faults skipped under `on_error: skip`) and "devices_never_opened" (the
/// names of device nodes that never opened their device). Each node also has
/// "rejected_nonfinite", "wakeups" and "warnings", and each metric "unit" (the SI unit of
/// its rmse_m, max_abs_m and rms_truth_m: "m", "m/s", "m/s^2", ...).
nlohmann::json run_summary_json(const Graph& graph, const RunResult& result);

}  // namespace tipcast
