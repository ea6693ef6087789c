// Runs pipelines with device nodes on the realtime clock inside the test process: the
// devices and basic plugins (and vision's, when built), every message kept per topic.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tipcast/graph.hpp"
#include "tipcast/runtime.hpp"

namespace devices_test {

const tipcast::PluginRegistry& registry();
tipcast::Graph build(const std::string& yaml);

/// Messages seen so far, readable from other threads while the run goes on.
class Seen {
 public:
  void add(const std::string& topic, const tipcast::Message& m);
  std::vector<tipcast::Message> topic(const std::string& name) const;
  std::size_t count(const std::string& name) const;
  std::vector<std::string> events() const;
  bool any_event_contains(const std::string& text) const;

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<tipcast::Message>> topics_;
  std::vector<std::string> events_;
};

struct LiveRun {
  /// Set before run_live: RunOptions::allow_missing_devices.
  bool allow_missing_devices = false;
  tipcast::RunResult result;
  Seen seen;
  /// What the run logged for the console (RunOptions::log_warning), in order.
  std::vector<std::string> log;
};

/// Runs `yaml` on the realtime clock for at most its duration. `script` runs on its own
/// thread with the runtime (to change parameters) and returns when the test has seen what
/// it waits for; the run is then stopped. A script that never returns is cut off by the
/// duration (the generous timeout), after which `script` is asked to give up via `cancel`.
void run_live(const std::string& yaml, LiveRun& out,
              const std::function<void(tipcast::Runtime&, const Seen&, const std::atomic<bool>& cancel)>& script);

/// Waits until `condition` holds or `cancel` is set; polls every 5 ms.
bool wait_for(const std::function<bool()>& condition, const std::atomic<bool>& cancel);

}  // namespace devices_test
