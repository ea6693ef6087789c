#include "harness.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <vector>

#include <memory>
#include <stdexcept>

#include "test_support.hpp"
#include "tipcast/pipeline.hpp"

namespace tipcast_test {

using namespace tipcast;

const PluginRegistry& test_registry() {
  static const PluginRegistry* registry = [] {
    // Deliberately leaked: nodes built by tests may live until static destruction.
    auto* r = new PluginRegistry();
    // Every in-tree plugin this build has made (families land one at a time), plus the fixture.
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(plugin_dir())) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("libtipcast_", 0) == 0 && entry.path().extension() == ".so") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    files.emplace_back(TIPCAST_TESTNODES_PLUGIN);
    for (const auto& file : files) {
      if (auto why = r->load(file)) throw std::runtime_error("test registry: " + *why);
    }
    return r;
  }();
  return *registry;
}

Graph build_pipeline(const std::string& yaml, const std::string& file) {
  Diagnostics diags;
  PipelineConfig config = parse_pipeline(yaml, file, {}, diags);
  if (!diags.empty()) throw ConfigurationFailed(diags);
  return build_graph(std::move(config), test_registry());
}

std::string build_errors(const std::string& yaml, const std::string& file) {
  try {
    build_pipeline(yaml, file);
  } catch (const ConfigurationFailed& e) {
    return e.diagnostics().str();
  }
  return {};
}

const std::vector<Message>& Observed::topic(const std::string& name) const {
  static const std::vector<Message> none;
  auto it = topics.find(name);
  return it == topics.end() ? none : it->second;
}

int events_with(const Observed& o, const std::string& text) {
  int n = 0;
  for (const auto& e : o.events) n += e.find(text) != std::string::npos;
  return n;
}

const NodeStats& Observed::node(const std::string& name) const {
  for (const auto& n : result.nodes) {
    if (n.name == name) return n;
  }
  throw std::out_of_range("no node '" + name + "' in the run");
}

Observed run_graph(Graph graph, RunOptions options, const Hook& hook) {
  Observed observed;
  observed.realtime_speed = graph.realtime_speed;
  Runtime runtime(std::move(graph), std::move(options));
  runtime.add_observer([&](int, const Topic& topic, const Message& m) {
    observed.topics[topic.name].push_back(m);
    if (topic.name == kEventsTopic) observed.events.push_back(m.as<Event>().str());
    if (hook) hook(runtime, topic, m);
  });
  observed.result = runtime.run();
  return observed;
}

Observed run_pipeline(const std::string& yaml, const Hook& hook, const std::string& file) {
  Graph graph = build_pipeline(yaml, file);
  RunOptions options;
  options.clock = ClockMode::fast;
  options.duration = seconds_to_time(graph.config.duration_s);
  options.realtime_speed = graph.realtime_speed;
  return run_graph(std::move(graph), std::move(options), hook);
}

std::vector<double> scalar_values(const std::vector<Message>& messages) {
  std::vector<double> out;
  for (const auto& m : messages) out.push_back(m.as<Scalar>().value);
  return out;
}

std::vector<Time> capture_times(const std::vector<Message>& messages) {
  std::vector<Time> out;
  for (const auto& m : messages) out.push_back(m.t);
  return out;
}

std::vector<Time> delivery_times(const std::vector<Message>& messages) {
  std::vector<Time> out;
  for (const auto& m : messages) out.push_back(m.t_avail);
  return out;
}

std::string yaml_list(int n, const std::function<double(int)>& f) {
  std::ostringstream s;
  s.precision(17);
  s << '[';
  for (int i = 0; i < n; ++i) s << (i ? ", " : "") << f(i);
  s << ']';
  return s.str();
}

}  // namespace tipcast_test
