#include "devices_harness.hpp"

#include <filesystem>
#include <stdexcept>

#include "test_support.hpp"
#include "tipcast/diagnostics.hpp"
#include "tipcast/pipeline.hpp"
#include "tipcast/plugin_registry.hpp"

namespace devices_test {

using namespace tipcast;

const PluginRegistry& registry() {
  static const PluginRegistry* r = [] {
    auto* reg = new PluginRegistry();  // leaked: nodes may live until static destruction
    for (const char* name : {"libtipcast_devices.so", "libtipcast_basic.so", "libtipcast_vision.so"}) {
      const auto file = tipcast_test::plugin_dir() / name;
      if (!std::filesystem::exists(file) && std::string(name) == "libtipcast_vision.so") continue;
      if (auto why = reg->load(file)) throw std::runtime_error("devices test registry: " + *why);
    }
    return reg;
  }();
  return *r;
}

Graph build(const std::string& yaml) {
  Diagnostics diags;
  PipelineConfig config = parse_pipeline(yaml, "devices_test.yaml", {}, diags);
  if (!diags.empty()) throw ConfigurationFailed(diags);
  return build_graph(std::move(config), registry());
}

void Seen::add(const std::string& topic, const Message& m) {
  std::lock_guard lock(mutex_);
  topics_[topic].push_back(m);
  if (topic == kEventsTopic) events_.push_back(m.as<Event>().str());
}

std::vector<Message> Seen::topic(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = topics_.find(name);
  return it == topics_.end() ? std::vector<Message>{} : it->second;
}

std::size_t Seen::count(const std::string& name) const {
  std::lock_guard lock(mutex_);
  auto it = topics_.find(name);
  return it == topics_.end() ? 0 : it->second.size();
}

std::vector<std::string> Seen::events() const {
  std::lock_guard lock(mutex_);
  return events_;
}

bool Seen::any_event_contains(const std::string& text) const {
  std::lock_guard lock(mutex_);
  for (const auto& e : events_) {
    if (e.find(text) != std::string::npos) return true;
  }
  return false;
}

void run_live(const std::string& yaml, LiveRun& out,
              const std::function<void(Runtime&, const Seen&, const std::atomic<bool>&)>& script) {
  Graph graph = build(yaml);
  RunOptions options;
  options.clock = ClockMode::realtime;
  options.duration = seconds_to_time(graph.config.duration_s);
  options.allow_missing_devices = out.allow_missing_devices;
  options.log_warning = [&out](const std::string& line) { out.log.push_back(line); };  // the run thread only
  Runtime runtime(std::move(graph), std::move(options));
  runtime.add_observer([&](int, const Topic& topic, const Message& m) { out.seen.add(topic.name, m); });
  std::atomic<bool> cancel{false};
  std::thread driver([&] {
    script(runtime, out.seen, cancel);
    runtime.request_stop();
  });
  out.result = runtime.run();
  cancel = true;
  driver.join();
}

bool wait_for(const std::function<bool()>& condition, const std::atomic<bool>& cancel) {
  while (!cancel.load()) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return condition();
}

}  // namespace devices_test
