// A validated graph of instantiated nodes and the topics that connect them.
//
// build_graph() checks everything it can before a run starts and reports every problem
// at once: unknown kinds (with a suggestion), unknown or mistyped parameters, values out
// of range, unknown nodes or outputs in input references, unconnected inputs, port type
// mismatches, cycles not broken by a delay node, and errors a node's configure() raises.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tipcast/diagnostics.hpp"
#include "tipcast/pipeline.hpp"
#include "tipcast/plugin_registry.hpp"

namespace tipcast {

/// The runtime's own topic of parameter changes and faults (type event).
inline constexpr const char* kEventsTopic = "runtime/events";

struct InputBinding {
  int topic = -1;  ///< -1: unconnected (optional input)
  std::size_t queue_size = 1024;
  QueuePolicy policy = QueuePolicy::block;
};

struct GraphNode {
  std::string name;
  const KindInfo* kind = nullptr;
  std::unique_ptr<Node> node;
  NodeSpec spec;
  std::vector<InputBinding> inputs;  ///< one per spec input
  std::vector<int> output_topics;    ///< one per spec output
  ErrorPolicy on_error = ErrorPolicy::stop;
  std::uint64_t seed = 0;
  std::map<std::string, ParamValue> param_values;  ///< every parameter's value as assigned
};

struct Subscriber {
  int node = -1;
  int input = -1;
};

struct Topic {
  std::string name;
  MessageType type = MessageType::event;
  int producer = -1;  ///< node index; -1 for the runtime's own topics
  std::vector<Subscriber> subscribers;
};

struct Graph {
  PipelineConfig config;
  std::vector<GraphNode> nodes;  ///< in the order of the pipeline file
  std::vector<Topic> topics;     ///< topic 0 is kEventsTopic
  double realtime_speed = 1.0;   ///< requested by a node's configure() (replay speed)
  int find_node(std::string_view name) const;
  int find_topic(std::string_view name) const;
};

/// Instantiates and checks the graph. Throws ConfigurationFailed with every diagnostic.
Graph build_graph(PipelineConfig config, const PluginRegistry& registry);

/// Derives a node's seed from the pipeline seed and its name (stable across runs and
/// across unrelated edits of the pipeline).
std::uint64_t node_seed(std::uint64_t pipeline_seed, std::string_view node_name);

}  // namespace tipcast
