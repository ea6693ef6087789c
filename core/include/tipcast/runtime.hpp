// The discrete-event runtime that runs a Graph.
//
// Every published message is delivered to its subscribers at its `t_avail`, and every
// wake-up at its time, in one total order: time, then the order in which the events were
// scheduled (a counter). Nodes run on one thread, so a run with the same seed and the
// same parameter changes produces bit-identical outputs. In `fast` mode simulated time
// runs as fast as the machine allows; in `realtime` mode each delivery waits for its
// wall-clock time and the lateness of late deliveries is measured.
//
// Thread safety: run() is called on one thread. set_parameter(), parameters(),
// request_stop(), stats(), now(), lateness() and running() may be called from any thread while it runs.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tipcast/graph.hpp"

namespace tipcast {

namespace detail {
struct RuntimeImpl;
}

struct RunOptions {
  ClockMode clock = ClockMode::fast;
  Time duration = 10 * kNanosPerSecond;
  /// Pacing of realtime mode: simulated seconds per wall second.
  double realtime_speed = 1.0;
  /// Called on the run thread about every 200 ms of wall time with (now, duration).
  std::function<void(Time, Time)> progress;
  /// Realtime mode: a delivery this late (s) publishes an event on kEventsTopic naming the
  /// node that took most of the wall time since the previous such event (at most one per
  /// `late_event_interval_s` of wall time); 0 turns the events off.
  double late_event_s = 0.5;
  double late_event_interval_s = 5.0;
  /// The console line of what a user at a terminal must see, called on the run thread: the
  /// first time a node warns a text (Context::warn, as "NODE: text"), the first time a node's
  /// fault is skipped under `on_error: skip` (the fault's event text), and, after finish(),
  /// once per such text that came again, with its count. Unset, nothing is logged (the
  /// events and counters are the same). The library has no console of its own: the command
  /// line sets this to spdlog::warn.
  std::function<void(const std::string&)> log_warning;
  /// A device node (NodeSpec::device) that never opened its device during the run fails
  /// the run (ok false, naming the devices; exit 1) unless this is set (the command line's
  /// --allow-missing-devices). The devices are listed in RunResult::devices_never_opened
  /// either way.
  bool allow_missing_devices = false;
};

struct NodeStats {
  std::string name;
  std::string kind;
  std::uint64_t in = 0;        ///< messages delivered to the node
  std::uint64_t out = 0;       ///< messages it published
  std::uint64_t dropped = 0;   ///< queue drops plus rejected (non-finite) publications
  std::uint64_t rejected_nonfinite = 0;
  std::uint64_t errors = 0;    ///< process() calls that threw
  std::uint64_t wakeups = 0;
  double mean_ns = 0.0;        ///< processing time per call
  double p99_ns = 0.0;
  std::uint64_t warnings = 0;  ///< Context::warn() calls, repeats included
  bool device = false;         ///< a device node (NodeSpec::device)
  bool device_opened = false;  ///< a device node that called Context::device_opened()
};

/// One distinct warning of a run (Context::warn): which node, its text, how often.
struct WarningCount {
  std::string node;
  std::string text;
  std::uint64_t count = 0;
};

struct RunResult {
  bool ok = true;
  std::string error;  ///< what stopped the run, naming the node, when !ok
  bool interrupted = false;
  Time sim_end = 0;
  double wall_s = 0.0;
  double max_lateness_s = 0.0;   ///< realtime mode: the latest delivery
  double mean_lateness_s = 0.0;
  std::uint64_t late_events = 0;  ///< realtime lateness events published (see RunOptions)
  /// The node whose process() calls took the most wall time over the run, and that time as
  /// a share of the run's wall time: where a run that falls behind the clock spends it.
  std::string busiest_node;
  double busiest_share = 0.0;
  std::vector<NodeStats> nodes;
  /// What each node reported (Node::metrics()), for the summary's "metrics".
  std::map<std::string, nlohmann::json> metrics;
  /// Every node's warnings, repeats included (the sum of NodeStats::warnings), and the
  /// distinct ones in the order they first came.
  std::uint64_t warnings = 0;
  std::vector<WarningCount> warning_texts;
  /// process() calls that threw and were skipped under `on_error: skip`.
  std::uint64_t skipped_faults = 0;
  /// Device nodes that never opened their device, in pipeline order (see
  /// RunOptions::allow_missing_devices).
  std::vector<std::string> devices_never_opened;
};

/// Realtime lateness so far: how late deliveries were against the wall clock.
struct LatenessStats {
  double mean_s = 0.0;
  double max_s = 0.0;
  std::uint64_t n = 0;  ///< deliveries measured (zero in fast mode)
};

/// What keeps `graph` from running under `options`, found before anything starts: a device
/// node (NodeSpec::device) on the fast clock, reported at its `kind:` in the pipeline file.
/// Empty: it may run. run() refuses such a run too (ok false with the first message), for
/// callers that did not check.
Diagnostics check_run(const Graph& graph, const RunOptions& options);

/// Sees every published message (and every event), on the run thread. Must not block.
using TopicObserver = std::function<void(int topic_index, const Topic&, const Message&)>;

/// A runtime parameter change as the node received it.
struct ParameterChange {
  std::string node;
  std::string param;
  ParamValue old_value;
  ParamValue new_value;
  Time t = 0;  ///< simulated time at which the node got the value
};

/// Hears every applied parameter change, on the run thread, after the node got it and
/// before the change's event is published. Must not block.
using ParameterObserver = std::function<void(const ParameterChange&)>;

class Runtime {
 public:
  Runtime(Graph graph, RunOptions options);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  const Graph& graph() const;

  /// Adds an observer; call before run().
  void add_observer(TopicObserver observer);
  /// Adds a parameter change observer; call before run().
  void add_parameter_observer(ParameterObserver observer);

  /// Runs until the duration, a stop request, or a fault under `on_error: stop`.
  RunResult run();

  /// Requests a runtime parameter change; validated now (its range, and its struct's
  /// validate() with the other current values), applied between two process() calls of the
  /// node, told to the parameter observers, then announced on kEventsTopic. Returns the
  /// refusal reason.
  std::optional<std::string> set_parameter(const std::string& node, const std::string& param, const ParamValue& value);

  /// Current parameter values of a node (thread-safe snapshot).
  std::map<std::string, ParamValue> parameters(const std::string& node) const;

  /// Stops the run at the next event (e.g. from a signal handler thread).
  void request_stop();

  /// Counters so far (thread-safe snapshot).
  std::vector<NodeStats> stats() const;

  /// Simulated time reached so far.
  Time now() const;

  /// Realtime lateness so far (thread-safe snapshot, e.g. for a live monitor).
  LatenessStats lateness() const;

  /// True from the start of run() until it returns (thread-safe).
  bool running() const;

 private:
  std::unique_ptr<detail::RuntimeImpl> impl_;
};

}  // namespace tipcast
