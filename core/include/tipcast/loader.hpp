// From a pipeline file to a validated graph: parse, load plugins, build.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "tipcast/graph.hpp"

namespace tipcast {

/// Thrown when plugin libraries are refused; one reason per line.
class PluginLoadFailed : public std::runtime_error {
 public:
  explicit PluginLoadFailed(std::vector<std::string> reasons);
  const std::vector<std::string>& reasons() const { return reasons_; }

 private:
  std::vector<std::string> reasons_;
};

/// A graph together with the registry its nodes came from. The registry is declared
/// first so that it outlives the nodes.
struct LoadedPipeline {
  std::shared_ptr<PluginRegistry> registry;
  Graph graph;
};

/// Parses the file with overrides, loads the default plugins and the pipeline's
/// `plugin_path:`, and builds the graph. Throws ConfigurationFailed (diagnostics sorted
/// by position) or PluginLoadFailed.
LoadedPipeline load_pipeline_graph(const std::string& file, const std::vector<Override>& overrides);

/// Loads the default plugin search path; throws PluginLoadFailed on any refusal.
std::shared_ptr<PluginRegistry> load_default_plugins();

}  // namespace tipcast
