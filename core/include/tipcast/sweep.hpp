// Parameter sweeps: grid expansion and the summary tables of `tipcast sweep`.
//
// summary.csv has one row per run and eval node: the grid values, then
// eval,rmse_m,max_abs_m,n,rms_truth_m, then status (ok, or why the run failed).
// summary.md lays the same out like Table 6.1 of the thesis: one row per combination,
// RMSE and max error in mm per eval node, and a mean-RMSE row.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tipcast/node.hpp"

namespace tipcast {

struct GridAxis {
  std::string key;                  ///< NODE.PARAM or args.NAME
  std::vector<std::string> values;  ///< as written
};

/// Parses "KEY=V1,V2,..."; returns the reason when malformed.
std::optional<std::string> parse_grid_axis(const std::string& text, GridAxis& out);

/// Every combination, the first axis varying slowest.
std::vector<std::vector<std::string>> grid_combinations(const std::vector<GridAxis>& axes);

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
