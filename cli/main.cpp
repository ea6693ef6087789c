// tipcast: command-line entry point.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "identify_rig.hpp"
#include "tipcast/diagnostics.hpp"
#include "stop_signals.hpp"

namespace {

/// The command the user gave (`identify motor` rather than `identify`).
const CLI::App* chosen_command(const CLI::App& app) {
  const CLI::App* at = &app;
  for (bool deeper = true; deeper;) {
    deeper = false;
    for (const CLI::App* sub : at->get_subcommands()) {
      at = sub;
      deeper = true;
      break;
    }
  }
  return at;
}

/// For each `--word` the chosen command does not know: the error, with the nearest option
/// it does know as "did you mean", as the pipeline errors do. False when there is none to
/// name (a stray positional argument): CLI11's own message says it then.
bool report_unknown_options(const CLI::App& app, int argc, char** argv) {
  const CLI::App* command = chosen_command(app);
  std::vector<std::string> known;
  for (const CLI::Option* opt : command->get_options()) {
    for (const auto& name : opt->get_lnames()) known.push_back("--" + name);
  }
  bool any = false;
  for (int i = 1; i < argc; ++i) {
    std::string word = argv[i];
    if (word == "--") break;
    if (word.rfind("--", 0) != 0) continue;
    word = word.substr(0, word.find('='));
    if (std::find(known.begin(), known.end(), word) != known.end()) continue;
    const std::string best = tipcast::closest_name(word, known);
    std::fprintf(stderr, "tipcast %s: error: unknown option '%s'%s\n", command->get_name().c_str(), word.c_str(),
                 best.empty() ? "" : ("; did you mean '" + best + "'?").c_str());
    any = true;
  }
  if (any) std::fprintf(stderr, "Run with --help for more information.\n");
  return any;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tipcast::cli;
  // CLI11's own PositiveNumber check prints its range as 0.000000 to DBL_MAX in 300 digits.
  const CLI::Validator positive_seconds(
      [](std::string& text) -> std::string {
        std::size_t used = 0;
        double v = 0;
        try {
          v = std::stod(text, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != text.size() || !std::isfinite(v) || !(v > 0)) {
          return std::string("must be a number of seconds above 0, got '").append(text).append("'");
        }
        return {};
      },
      "SECONDS");
  CLI::App app{"tipcast: predicts the tip vibration of a mobile flexible-link manipulator from cheap sensors"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "tipcast 0.1.0");

  RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "run a pipeline");
  run_cmd->add_option("FILE", run.file, "pipeline file (YAML)")->required();
  run_cmd->add_option("--set", run.sets, "override NODE.PARAM=VALUE or args.NAME=VALUE (repeatable)");
  run_cmd->add_option("--duration", run.duration_s, "simulated seconds to run (overrides the file)")
      ->check(positive_seconds);
  run_cmd->add_flag("--forever", run.forever,
                    "run until Ctrl-C or SIGTERM, which end it cleanly (exit 0) instead of the file's duration; "
                    "with --fast it runs flat out until stopped");
  auto* fast = run_cmd->add_flag("--fast", run.fast, "run on simulated time as fast as possible");
  auto* realtime = run_cmd->add_flag("--realtime", run.realtime, "pace the run to the wall clock");
  fast->excludes(realtime);
  run_cmd->add_option("--record", run.record_dir,
                      "record every topic into DIR (docs/recording-format.md); DIR must be new or empty");
  run_cmd->add_flag("--overwrite", run.overwrite, "--record into an existing recording: delete it first");
  run_cmd->add_flag("--allow-missing-devices", run.allow_missing_devices,
                    "a device node that never opened its device does not fail the run (exit 0, not 1)");
  run_cmd->add_option("--summary-json", run.summary_json, "write the run summary (JSON) to FILE");
  run_cmd->add_option("--listen", run.listen, "monitoring server address HOST:PORT (default 127.0.0.1:8765)");
  run_cmd->add_flag("--no-server", run.no_server, "do not start the monitoring server");
  run_cmd->add_option("--token", run.token, "token that allows changes over the network (or TIPCAST_TOKEN)");
  run_cmd->add_flag("--quiet", run.quiet, "no progress line, warnings and errors only");

  std::string validate_file;
  std::vector<std::string> validate_sets;
  auto* validate_cmd = app.add_subcommand("validate", "check a pipeline file without running it");
  validate_cmd->add_option("FILE", validate_file, "pipeline file (YAML)")->required();
  validate_cmd->add_option("--set", validate_sets, "override NODE.PARAM=VALUE or args.NAME=VALUE");

  bool plugins_json = false;
  std::string plugins_kind;
  auto* plugins_cmd = app.add_subcommand("plugins", "list node kinds with their ports and parameters");
  plugins_cmd->add_option("KIND", plugins_kind, "show only this node kind (e.g. fusion.ekf)");
  plugins_cmd->add_flag("--json", plugins_json, "machine-readable output");

  std::string graph_file;
  std::vector<std::string> graph_sets;
  bool graph_dot = false;
  auto* graph_cmd = app.add_subcommand("graph", "show a pipeline's nodes and connections");
  graph_cmd->add_option("FILE", graph_file, "pipeline file (YAML)")->required();
  graph_cmd->add_option("--set", graph_sets, "override NODE.PARAM=VALUE or args.NAME=VALUE");
  graph_cmd->add_flag("--dot", graph_dot, "Graphviz output");

  SweepArgs sweep;
  auto* sweep_cmd = app.add_subcommand("sweep", "run every case of a cases file and every combination of parameter grids");
  sweep_cmd->add_option("FILE", sweep.file, "pipeline file (YAML)")->required();
  sweep_cmd->add_option("--grid", sweep.grids, "KEY=V1,V2,... (repeatable)");
  sweep_cmd->add_option("--cases", sweep.cases_file,
                        "YAML list of {name: NAME, set: {KEY: VALUE, ...}}: one run per case (crossed with the grids)");
  sweep_cmd->add_option("--set", sweep.sets, "fixed override for every run");
  sweep_cmd->add_option("--jobs", sweep.jobs, "runs in parallel")->check(CLI::Range(1, 256));
  sweep_cmd->add_option("--out", sweep.out_dir, "output directory")->required();
  auto* sweep_fast = sweep_cmd->add_flag("--fast", sweep.fast, "run on simulated time (the default for sweeps)");
  sweep_cmd->add_flag("--realtime", sweep.realtime, "pace every run to the wall clock instead")->excludes(sweep_fast);
  sweep_cmd->add_option("--duration", sweep.duration_s, "simulated seconds per run")->check(positive_seconds);
  sweep_cmd->add_flag("--quiet", sweep.quiet, "no per-run progress lines");

  std::string identify_file;
  bool identify_json = false;
  auto* identify_cmd = app.add_subcommand("identify", "identify model constants from test data");
  identify_cmd->require_subcommand(1);
  auto* identify_motor_cmd =
      identify_cmd->add_subcommand("motor", "DC motor constants (thesis Table 4.4) from a CSV of test data");
  identify_motor_cmd->add_option("FILE", identify_file, "test data (CSV, columns below)")->required();
  identify_motor_cmd->add_flag("--json", identify_json, "machine-readable output");
  identify_motor_cmd->footer(identify_motor_help());
  auto* identify_accel_cmd = identify_cmd->add_subcommand(
      "accel", "accelerometer offsets and gains (thesis Tables 4.2, 4.3) from static captures");
  identify_accel_cmd->add_option("FILE", identify_file, "captures (CSV, columns below)")->required();
  identify_accel_cmd->add_flag("--json", identify_json, "machine-readable output");
  identify_accel_cmd->footer(identify_accel_help());
  IdentifyRigArgs identify_rig;
  auto* identify_rig_cmd = identify_cmd->add_subcommand(
      "rig", "beam mode, platform response both ways, camera delay and accelerometer bias from a recording");
  identify_rig_cmd->add_option("REC", identify_rig.dir, "recording directory (docs/recording-format.md)")->required();
  identify_rig_cmd->add_option("--out", identify_rig.out, "write the identified preset (YAML) to FILE");
  identify_rig_cmd->add_option("--camera", identify_rig.camera, "image topic of the tip-LED camera")->capture_default_str();
  identify_rig_cmd->add_option("--deflection", identify_rig.deflection,
                               "scalar topic of tip deflections (m) to fit instead of tracking the frames");
  identify_rig_cmd->add_option("--encoder", identify_rig.encoder, "count topic of the wheel encoder")->capture_default_str();
  identify_rig_cmd->add_option("--voltage", identify_rig.voltage, "scalar topic of the motor voltage")->capture_default_str();
  identify_rig_cmd->add_option("--accel", identify_rig.accel, "vector3 topic of the raw accelerometer (V)")->capture_default_str();
  identify_rig_cmd->add_option("--counts-per-rev", identify_rig.counts_per_rev, "encoder counts per wheel revolution")
      ->capture_default_str()->check(CLI::PositiveNumber);
  identify_rig_cmd->add_option("--wheel-radius", identify_rig.wheel_radius, "driving wheel radius, m")
      ->capture_default_str()->check(CLI::PositiveNumber);
  identify_rig_cmd->add_option("--px-per-m", identify_rig.px_per_m, "camera image scale at the tip, px/m")
      ->capture_default_str()->check(CLI::PositiveNumber);
  identify_rig_cmd->add_option("--x-rest", identify_rig.x_rest, "LED column at zero deflection, px")->capture_default_str();
  identify_rig_cmd->add_flag("--json", identify_rig.json, "machine-readable output");
  identify_rig_cmd->add_flag("--quiet", identify_rig.quiet, "no progress lines");
  identify_rig_cmd->footer(identify_rig_help());

  // Without this CLI11 answers a mistyped command with "A subcommand is required".
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    const std::function<bool(CLI::App*)> all = [](CLI::App*) { return true; };
    for (const CLI::App* sub : app.get_subcommands(all)) {
      known |= sub->check_name(argv[1]);
      names.append(names.empty() ? "" : ", ").append(sub->get_name());
    }
    if (!known) {
      std::fprintf(stderr, "tipcast: error: unknown command '%s' (commands: %s)\n", argv[1], names.c_str());
      return kExitBadConfig;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ExtrasError& e) {
    if (!report_unknown_options(app, argc, argv)) app.exit(e);
    return kExitBadConfig;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadConfig;
  }

  // Log lines and warnings go to stderr with the progress line and the errors; stdout
  // carries only what a command outputs (validate's verdict, plugins --json, graph --dot).
  spdlog::set_default_logger(spdlog::stderr_color_mt("tipcast"));
  spdlog::set_pattern("[tipcast] %^%l%$: %v");
  try {
    if (*run_cmd) {
      install_stop_signal_handlers();  // before any plugin is loaded (stop_signals.hpp)
      return run_command(run);
    }
    restore_start_signal_mask();  // blocked since before main (stop_signals.hpp)
    if (*validate_cmd) return validate_command(validate_file, validate_sets);
    if (*plugins_cmd) return plugins_command(plugins_json, plugins_kind);
    if (*graph_cmd) return graph_command(graph_file, graph_sets, graph_dot);
    if (*sweep_cmd) return sweep_command(sweep);
    if (*identify_motor_cmd) return identify_motor_command(identify_file, identify_json);
    if (*identify_accel_cmd) return identify_accel_command(identify_file, identify_json);
    if (*identify_rig_cmd) return identify_rig_command(identify_rig);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitRunFailed;
  }
  return kExitBadConfig;
}
