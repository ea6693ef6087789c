// Parameter sweeps: grid expansion, case files and the summary tables of `tipcast sweep`.
//
// summary.csv has one row per run and eval node: the case name (only with --cases), the
// grid values, then eval,rmse_m,max_abs_m,n,rms_truth_m, then status (ok, or why the run failed).
// summary.md lays the same out like Table 6.1 of the thesis: one row per combination,
// RMSE and max error in mm per eval node, and a mean-RMSE row; then the distribution of
// each eval node's skill (rmse / rms_truth) and coverage over the runs, which
// distribution.csv also holds (docs/recording-format.md#sweep-summaries).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tipcast/diagnostics.hpp"

namespace tipcast {

struct GridAxis {
  std::string key;                  ///< NODE.PARAM or args.NAME
  std::vector<std::string> values;  ///< as written
};

/// Parses "KEY=V1,V2,..."; returns the reason when malformed.
std::optional<std::string> parse_grid_axis(const std::string& text, GridAxis& out);

/// Every combination, the first axis varying slowest.
std::vector<std::vector<std::string>> grid_combinations(const std::vector<GridAxis>& axes);

/// One case of a cases file (`tipcast sweep --cases FILE`): a named set of overrides, one run
/// (crossed with any --grid).
struct SweepCase {
  std::string name;
  std::vector<std::string> sets;   ///< "KEY=VALUE", in the file's order (a list or map value as flow YAML)
  std::vector<SourcePos> set_pos;  ///< where each KEY is written, for errors
  SourcePos pos;                   ///< where the case's `name` is written
};

/// Reads a cases file: a YAML list of `{name: NAME, set: {KEY: VALUE, ...}}`, KEY being
/// NODE.PARAM or args.NAME. Not a list, a case without a name, a duplicate name, an
/// unknown entry, a malformed or repeated KEY or a missing value go to `diags` as
/// FILE:LINE:COL errors. Whether the pipeline accepts each KEY=VALUE is for the caller.
std::vector<SweepCase> load_sweep_cases(const std::string& file, Diagnostics& diags);
/// Same, from YAML text; `file` names it in diagnostics.
std::vector<SweepCase> parse_sweep_cases(const std::string& text, const std::string& file, Diagnostics& diags);

/// The scores an evaluation node (eval.*) reports in the run summary's "metrics"
/// (docs/recording-format.md): read from that JSON, which the eval plugin writes.
struct EvalMetrics {
  double rmse_m = 0.0;
  double max_abs_m = 0.0;
  std::int64_t n = 0;
  double rms_truth_m = 0.0;
  std::string unit = "m";
  /// Share of the scored predictions inside their 95 % interval (eval.prediction_error
  /// with Prediction inputs only); absent otherwise.
  std::optional<double> coverage_95;

  /// rmse_m / rms_truth_m: 1 is what always predicting zero scores; NaN when the truth
  /// has no RMS (nothing scored, or a truth of zero).
  double skill() const;
};

/// Reads an eval node's metrics object; missing fields keep their defaults.
EvalMetrics eval_metrics_from_json(const nlohmann::json& j);

struct SweepRun {
  std::string case_name;            ///< the --cases case of this run; empty without --cases
  std::vector<std::string> values;  ///< one per axis
  bool ok = false;
  std::string error;
  std::map<std::string, EvalMetrics> metrics;
};

std::string sweep_summary_csv(const std::vector<GridAxis>& axes, const std::vector<SweepRun>& runs);
std::string sweep_summary_markdown(const std::string& title, const std::vector<GridAxis>& axes,
                                   const std::vector<SweepRun>& runs);

/// One eval node's scores over the runs of a sweep.
struct SweepDistribution {
  std::string eval;
  std::size_t runs = 0;      ///< runs whose skill counts (ok, with the node, truth RMS > 0)
  std::size_t dropped = 0;   ///< runs of the sweep that do not count (failed, node absent, no truth RMS)
  double skill_median = 0, skill_p90 = 0, skill_worst = 0;
  std::string worst_run;     ///< the case name and grid values of the worst run
  std::optional<double> coverage_median, coverage_min;  ///< over the runs that report coverage_95
};

/// Per eval node (sorted by name): median, 90th percentile (linear between order
/// statistics) and worst (largest) skill, and the median and smallest coverage_95.
std::vector<SweepDistribution> sweep_distribution(const std::vector<GridAxis>& axes, const std::vector<SweepRun>& runs);
/// distribution.csv: eval,runs,dropped,skill_median,skill_p90,skill_worst,worst_run,coverage_95_median,coverage_95_min
std::string sweep_distribution_csv(const std::vector<SweepDistribution>& dist);

}  // namespace tipcast
