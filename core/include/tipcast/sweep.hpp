// Parameter sweeps: grid expansion and the summary tables of `tipcast sweep`.
//
// summary.csv has one row per run and eval node: the grid values, then
// eval,rmse_m,max_abs_m,n,rms_truth_m, then status (ok, or why the run failed).
// summary.md lays the same out like Table 6.1 of the thesis: one row per combination,
// RMSE and max error in mm per eval node, and a mean-RMSE row.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tipcast {

struct GridAxis {
  std::string key;                  ///< NODE.PARAM or args.NAME
  std::vector<std::string> values;  ///< as written
};

/// Parses "KEY=V1,V2,..."; returns the reason when malformed.
std::optional<std::string> parse_grid_axis(const std::string& text, GridAxis& out);

/// Every combination, the first axis varying slowest.
std::vector<std::vector<std::string>> grid_combinations(const std::vector<GridAxis>& axes);

/// The scores an evaluation node (eval.*) reports in the run summary's "metrics"
/// (docs/recording-format.md): read from that JSON, which the eval plugin writes.
struct EvalMetrics {
  double rmse_m = 0.0;
  double max_abs_m = 0.0;
  std::int64_t n = 0;
  double rms_truth_m = 0.0;
  std::string unit = "m";
};

/// Reads an eval node's metrics object; missing fields keep their defaults.
EvalMetrics eval_metrics_from_json(const nlohmann::json& j);

struct SweepRun {
  std::vector<std::string> values;  ///< one per axis
  bool ok = false;
  std::string error;
  std::map<std::string, EvalMetrics> metrics;
};

std::string sweep_summary_csv(const std::vector<GridAxis>& axes, const std::vector<SweepRun>& runs);
std::string sweep_summary_markdown(const std::string& title, const std::vector<GridAxis>& axes,
                                   const std::vector<SweepRun>& runs);

}  // namespace tipcast
