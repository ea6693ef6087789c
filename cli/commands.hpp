// The tipcast subcommands (docs/cli.md). Each returns the process exit status (docs/cli.md#exit-status):
// 0 success, 1 failure while running, 2 bad usage or bad configuration.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tipcast/loader.hpp"
#include "tipcast/pipeline.hpp"

namespace tipcast::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadConfig = 2;

struct RunArgs {
  std::string file;
  std::vector<std::string> sets;
  std::optional<double> duration_s;
  bool forever = false;  ///< run until SIGINT/SIGTERM, which then end it cleanly (exit 0)
  bool fast = false;
  bool realtime = false;
  std::string record_dir;
  bool overwrite = false;              ///< --record into an existing recording empties it first
  bool allow_missing_devices = false;  ///< a device node that never opened does not fail the run
  std::string summary_json;
  std::string listen;
  bool no_server = false;
  std::string token;
  bool quiet = false;
};

struct SweepArgs {
  std::string file;
  std::vector<std::string> sets;
  std::vector<std::string> grids;
  std::string cases_file;  ///< --cases: a YAML list of {name, set: {KEY: VALUE}}, one run each (x the grids)
  int jobs = 1;
  std::string out_dir;
  bool fast = false;      ///< the default; accepted for symmetry with `run`
  bool realtime = false;  ///< pace every run to the wall clock instead
  bool quiet = false;
  std::optional<double> duration_s;
};

int run_command(const RunArgs& args);
int validate_command(const std::string& file, const std::vector<std::string>& sets);
/// Every node kind, or only `only_kind` (unknown: exit 2 with a suggestion).
int plugins_command(bool json, const std::string& only_kind = {});
int graph_command(const std::string& file, const std::vector<std::string>& sets, bool dot);
int sweep_command(const SweepArgs& args);
/// tipcast identify motor FILE.csv [--json]: DC motor constants from test data.
int identify_motor_command(const std::string& file, bool json);
/// The CSV format and exit status, shown after `tipcast identify motor --help`.
std::string identify_motor_help();
/// tipcast identify accel FILE.csv [--json]: accelerometer offsets and gains (Table 4.2).
int identify_accel_command(const std::string& file, bool json);
/// The capture format and exit status, shown after `tipcast identify accel --help`.
std::string identify_accel_help();

/// Parses `--set` texts; prints an error and returns nothing for a malformed one.
std::optional<std::vector<Override>> parse_sets(const std::vector<std::string>& sets);

/// Prints each configuration error on stderr, `FILE:LINE:COL: error: MESSAGE` a line.
void print_diagnostics(const Diagnostics& diags);

/// Loads and validates a pipeline, printing every configuration error on stderr;
/// returns nothing (exit status 2) when it cannot be built.
std::optional<LoadedPipeline> load_or_report(const std::string& file, const std::vector<std::string>& sets);

}  // namespace tipcast::cli
