// tipcast run: validate, then run a pipeline with optional recording, summary and server.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <thread>
#include <variant>

#include <spdlog/spdlog.h>

#include "commands.hpp"
#include "stop_signals.hpp"
#include "tipcast/recording.hpp"
#include "tipcast/runtime.hpp"
#include "tipcast/server/monitor.hpp"
#include "tipcast/summary.hpp"
#include "tipcast/sweep.hpp"

namespace tipcast::cli {

namespace {

/// The duration of a --forever run: the run ends by a stop request, not by reaching it.
/// Half the largest Time (146 years), so that a node adding a period to the end time, or
/// taking it through double seconds and back, cannot overflow.
constexpr Time kForever = std::numeric_limits<Time>::max() / 2;

/// One line on a terminal rewritten in place; on a pipe, a line per 10% of the run, or,
/// for a run without an end (--forever), the simulated time alone, a line per 10 s of wall time.
class ProgressLine {
 public:
  ProgressLine(bool enabled, bool endless)
      : enabled_(enabled), endless_(endless), tty_(isatty(STDERR_FILENO) == 1) {}
  void update(Time now, Time end, double wall_s) {
    if (!enabled_ || end <= 0) return;
    const double sim = time_to_seconds(now), total = time_to_seconds(end);
    const double factor = wall_s > 0 ? sim / wall_s : 0.0;
    if (endless_) {
      if (tty_) {
        std::fprintf(stderr, "\r[tipcast] %10.2f s simulated  x%.1f realtime  (Ctrl-C stops) ", sim, factor);
        shown_ = true;
      } else if (wall_s >= next_line_wall_s_) {
        next_line_wall_s_ = wall_s + 10.0;
        if (sim > 0) std::fprintf(stderr, "[tipcast] %.2f s simulated  x%.1f realtime\n", sim, factor);
      }
      return;
    }
    if (tty_) {
      std::fprintf(stderr, "\r[tipcast] %8.2f / %.2f s simulated  x%.1f realtime ", sim, total, factor);
      shown_ = true;
    } else {
      const int decile = static_cast<int>(10.0 * sim / total);
      if (decile <= last_decile_) return;
      last_decile_ = decile;
      std::fprintf(stderr, "[tipcast] %3d%%  %.2f / %.2f s simulated  x%.1f realtime\n", decile * 10, sim, total,
                   factor);
    }
  }
  void done() {
    if (shown_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_, endless_, tty_;
  bool shown_ = false;
  int last_decile_ = 0;
  double next_line_wall_s_ = 10.0;
};

/// Why FILE cannot be written, or empty: checked before the run, so that a typo in an
/// output path fails at once rather than after an hour's run.
std::string unwritable_reason(const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(file, ec)) return "it is a directory";
  fs::path dir = fs::path(file).parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::exists(dir, ec)) return "directory '" + dir.string() + "' does not exist";
  if (!fs::is_directory(dir, ec)) return "'" + dir.string() + "' is not a directory";
  if (access(dir.c_str(), W_OK) != 0) return "directory '" + dir.string() + "': " + std::strerror(errno);
  if (fs::exists(file, ec) && access(file.c_str(), W_OK) != 0) return std::strerror(errno);
  return {};
}

}  // namespace

int run_command(const RunArgs& args) {
  if (args.quiet) spdlog::set_level(spdlog::level::warn);
  if (args.forever && args.duration_s) {
    std::fprintf(stderr,
                 "tipcast run: error: --duration and --forever exclude each other (--forever runs until Ctrl-C or "
                 "SIGTERM)\n");
    return kExitBadConfig;
  }
  if (!args.summary_json.empty()) {
    if (const auto why = unwritable_reason(args.summary_json); !why.empty()) {
      std::fprintf(stderr, "tipcast: error: --summary-json %s: cannot write the summary: %s\n",
                   args.summary_json.c_str(), why.c_str());
      return kExitBadConfig;
    }
  }
  auto loaded = load_or_report(args.file, args.sets);
  if (!loaded) return kExitBadConfig;
  Graph& graph = loaded->graph;

  RunOptions options;
  options.clock = args.fast ? ClockMode::fast : args.realtime ? ClockMode::realtime : graph.config.clock;
  options.duration = args.forever ? kForever : seconds_to_time(args.duration_s.value_or(graph.config.duration_s));
  options.realtime_speed = graph.realtime_speed;

  // Recording: check the topic list before anything starts.
  options.allow_missing_devices = args.allow_missing_devices;
  // What a user at a terminal must see: a node's warning, once per text, and the repeats at the end.
  options.log_warning = [](const std::string& text) { spdlog::warn("{}", text); };

  std::unique_ptr<RecordingWriter> recorder;
  std::vector<int> record_index;
  RecordingMeta meta;
  if (!args.record_dir.empty()) {
    meta.pipeline = graph.config.name;
    meta.seed = graph.config.seed;
    record_index.assign(graph.topics.size(), -1);
    for (const auto& name : graph.config.record_topics) {
      if (graph.find_topic(name) < 0) {
        std::fprintf(stderr, "%s:0:0: error: record.topics: no topic '%s'\n", args.file.c_str(), name.c_str());
        return kExitBadConfig;
      }
    }
    for (std::size_t i = 0; i < graph.topics.size(); ++i) {
      const auto& t = graph.topics[i];
      const auto& wanted = graph.config.record_topics;
      if (!wanted.empty() && std::find(wanted.begin(), wanted.end(), t.name) == wanted.end()) continue;
      record_index[i] = static_cast<int>(meta.topics.size());
      meta.topics.push_back(RecordedTopic{t.name, t.type, topic_file_name(t.name)});
    }
  }
  // Everything that refuses the run is checked before anything is deleted or started.
  if (const Diagnostics refused = check_run(graph, options); !refused.empty()) {
    print_diagnostics(refused);
    return kExitBadConfig;
  }
  if (!args.record_dir.empty() && args.overwrite) {
    // --overwrite would delete what a node is about to read (a replay's recording): any
    // path parameter naming the output directory.
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path out = fs::weakly_canonical(args.record_dir, ec);
    for (const auto& n : graph.nodes) {
      for (const ParamSpec& p : n.spec.params()) {
        const auto* text = p.path ? std::get_if<std::string>(&n.param_values.at(p.name)) : nullptr;
        if (!text || text->empty()) continue;
        const fs::path in = fs::path(graph.config.dir) / *text;  // an absolute *text stays as it is
        if (!ec && fs::weakly_canonical(in, ec) == out) {
          std::fprintf(stderr, "tipcast: error: --record %s --overwrite: node '%s' replays that recording; record elsewhere\n",
                       args.record_dir.c_str(), n.name.c_str());
          return kExitBadConfig;
        }
      }
    }
  }
  if (!args.record_dir.empty()) {
    try {
      prepare_recording_dir(args.record_dir, args.overwrite);  // with --overwrite: deletes the old one
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tipcast: error: --record %s\n", e.what());
      return kExitBadConfig;
    }
    try {
      recorder = std::make_unique<RecordingWriter>(args.record_dir, meta, RecordingOptions{.overwrite = args.overwrite});
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tipcast: error: --record %s\n", e.what());
      return kExitRunFailed;
    }
  }

  const auto wall_start = std::chrono::steady_clock::now();
  ProgressLine progress(!args.quiet, args.forever);
  options.progress = [&](Time now, Time end) {
    progress.update(now, end, std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
  };
  const std::string pipeline_name = graph.config.name;
  const YAML::Node server_block = graph.config.server;
  Runtime runtime(std::move(graph), options);
  // From here to the end (the recording's close and the summary included) a stop request
  // stops the run; a second one ends the process at once.
  // With --forever the first one is how the run is meant to end, not a warning.
  StopSignalWatcher stop_watcher([&runtime, forever = args.forever](int sig) {
    spdlog::log(forever ? spdlog::level::info : spdlog::level::warn,
                "{} received: stopping and flushing (send it again to quit at once)", sig == SIGINT ? "SIGINT" : "SIGTERM");
    runtime.request_stop();
  });
  // A --forever run whose sources all finish (a replay) ends by itself; the runtime then
  // reports the end time it was given. The last message's time is where it really ended.
  Time last_message_t = 0;
  if (args.forever) {
    runtime.add_observer([&last_message_t](int, const Topic&, const Message& msg) {
      last_message_t = std::max({last_message_t, msg.t, msg.t_avail});
    });
  }

  std::string record_error;
  if (recorder) {
    runtime.add_observer([&](int topic_index, const Topic&, const Message& msg) {
      if (!record_error.empty()) return;
      const int idx = record_index[topic_index];
      if (idx < 0) return;
      try {
        recorder->write(idx, msg);
      } catch (const std::exception& e) {
        record_error = e.what();
        runtime.request_stop();
      }
    });
  }

  std::unique_ptr<server::MonitorServer> monitor;
  if (!args.no_server) {
    server::ServerOptions so;
    try {
      server::apply_server_block(server_block, so);  // listen and the server's limits
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s:0:0: error: %s\n", args.file.c_str(), e.what());
      return kExitBadConfig;
    }
    if (!args.listen.empty()) so.listen = args.listen;
    so.token = args.token;
    if (so.token.empty()) {
      if (const char* env = std::getenv("TIPCAST_TOKEN")) so.token = env;
    }
    // An address the user asked for (--listen, the pipeline's server.listen) must be served;
    // the built-in default may be taken (another run): then the run goes on without a server.
    const bool asked = !args.listen.empty() || (server_block && server_block.IsMap() && server_block["listen"]);
    if (server::monitor_available()) {
      try {
        monitor = server::start_monitor(runtime, so);
      } catch (const std::exception& e) {
        if (asked) {
          std::fprintf(stderr, "tipcast: error: monitoring server: %s\n", e.what());
          return kExitRunFailed;
        }
        spdlog::warn("monitoring server not started: {} (use --listen HOST:PORT)", e.what());
      }
      if (monitor) spdlog::info("monitoring on http://{}/", monitor->address());
    } else {
      spdlog::debug("this build has no monitoring server; running without one");
    }
  }

  const char* clock_name = options.clock == ClockMode::fast ? "fast" : "realtime";
  if (args.forever) {
    spdlog::info("running {} ({} clock) until Ctrl-C or SIGTERM{}", pipeline_name, clock_name,
                 options.clock == ClockMode::fast ? ", as fast as the machine can" : "");
    if (monitor) spdlog::info("open http://{}/ in a browser; Ctrl-C stops the run", monitor->address());
  } else {
    spdlog::info("running {} ({} clock, {} s)", pipeline_name, clock_name, time_to_seconds(options.duration));
  }
  RunResult result;
  result = runtime.run();
  progress.done();
  if (args.forever && !result.interrupted && result.sim_end == options.duration) result.sim_end = last_message_t;
  monitor.reset();
  if (recorder) {
    try {
      recorder->close();
    } catch (const std::exception& e) {
      if (record_error.empty()) record_error = e.what();
    }
  }
  if (!record_error.empty()) {
    result.ok = false;
    result.error = "recording: " + record_error;
  }
  if (!args.summary_json.empty()) {
    errno = 0;
    std::ofstream out(args.summary_json);
    out << run_summary_json(runtime.graph(), result).dump(2) << "\n";
    out.flush();
    if (!out) {
      std::fprintf(stderr, "tipcast: error: %s: cannot write the summary: %s\n", args.summary_json.c_str(),
                   errno != 0 ? std::strerror(errno) : "write failed");
      return kExitRunFailed;
    }
  }
  for (const auto& [name, report] : result.metrics) {
    if (!report.contains("rmse_m")) continue;  // a node's own figures (a guard's), not a score
    const EvalMetrics m = eval_metrics_from_json(report);
    // Deflections read best in mm; any other quantity in its own SI unit.
    const bool metres = m.unit == "m";
    const double scale = metres ? 1e3 : 1.0;
    const std::string unit = metres ? "mm" : m.unit;
    const auto num = [metres](double v) { return metres ? fmt::format("{:.3f}", v) : fmt::format("{:.4g}", v); };
    spdlog::info("{}: rmse {} {}, max {} {} over {} samples (rms truth {} {})", name, num(m.rmse_m * scale), unit,
                 num(m.max_abs_m * scale), unit, m.n, num(m.rms_truth_m * scale), unit);
  }
  if (options.clock == ClockMode::realtime) {
    spdlog::info("realtime lateness: mean {:.3f} ms, max {:.3f} ms", result.mean_lateness_s * 1e3,
                 result.max_lateness_s * 1e3);
  }
  if (result.warnings > 0) {
    spdlog::warn("{} warning{} from {} distinct cause{} (on runtime/events; counted per node in the summary)",
                 result.warnings, result.warnings == 1 ? "" : "s", result.warning_texts.size(),
                 result.warning_texts.size() == 1 ? "" : "s");
  }
  if (!result.ok) {
    std::fprintf(stderr, "tipcast: error: %s\n", result.error.c_str());
    return kExitRunFailed;
  }
  if (result.interrupted && args.forever) {
    spdlog::info("stopped by {} at t={} s; outputs flushed", stop_signal_received() == SIGTERM ? "SIGTERM" : "SIGINT",
                 format_time(result.sim_end));
  } else if (result.interrupted) {
    spdlog::warn("interrupted at t={} s; outputs flushed", format_time(result.sim_end));
    return kExitRunFailed;
  }
  spdlog::info("done: {} s simulated in {:.3f} s", format_time(result.sim_end), result.wall_s);
  return kExitOk;
}

}  // namespace tipcast::cli
