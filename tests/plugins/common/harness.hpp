// Runs pipelines written as YAML text through a Runtime inside the test process and keeps
// every message delivered, per topic, for the plugin tests.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "tipcast/graph.hpp"
#include "tipcast/runtime.hpp"

namespace tipcast_test {

/// Every in-tree plugin of this build plus the test.sequence fixture, loaded
/// once and kept for the life of the process (nodes must not outlive their library).
const tipcast::PluginRegistry& test_registry();

/// Parses and builds a pipeline; throws tipcast::ConfigurationFailed like the binary would.
/// `file` names the pipeline in diagnostics and anchors its relative paths.
tipcast::Graph build_pipeline(const std::string& yaml, const std::string& file = "test.yaml");

/// The diagnostics building `yaml` produces, one per line (empty when it builds).
std::string build_errors(const std::string& yaml, const std::string& file = "test.yaml");

struct Observed {
  tipcast::RunResult result;
  /// Every message delivered on each topic, in delivery order.
  std::map<std::string, std::vector<tipcast::Message>> topics;
  /// Texts published on runtime/events.
  std::vector<std::string> events;
  double realtime_speed = 1.0;

  const std::vector<tipcast::Message>& topic(const std::string& name) const;
  const tipcast::NodeStats& node(const std::string& name) const;
};

/// Called for every delivered message, before its subscribers see it (on the run thread).
using Hook = std::function<void(tipcast::Runtime&, const tipcast::Topic&, const tipcast::Message&)>;

/// Builds and runs a pipeline on the fast clock for its `duration:`.
Observed run_pipeline(const std::string& yaml, const Hook& hook = {}, const std::string& file = "test.yaml");
/// Runs a built graph with the given options.
Observed run_graph(tipcast::Graph graph, tipcast::RunOptions options, const Hook& hook = {});

/// How many of the run's events contain `text`.
int events_with(const Observed& o, const std::string& text);

std::vector<double> scalar_values(const std::vector<tipcast::Message>& messages);
std::vector<tipcast::Time> capture_times(const std::vector<tipcast::Message>& messages);
std::vector<tipcast::Time> delivery_times(const std::vector<tipcast::Message>& messages);

/// "[f(0), f(1), ...]" for i in [0, n), to 17 digits: a test.sequence parameter list.
std::string yaml_list(int n, const std::function<double(int)>& f);

/// Seconds to nanoseconds, for readable expectations.
inline tipcast::Time ns(double seconds) { return tipcast::seconds_to_time(seconds); }

}  // namespace tipcast_test
