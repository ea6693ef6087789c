// Pipeline files (docs/pipeline-file.md): parsing, argument substitution and overrides.
//
//   name: demo
//   clock: fast            # or realtime
//   duration: 25           # s
//   seed: 1
//   plugin_path: [plugins] # extra plugin directories, relative to this file
//   args: {amplitude: 1.0}
//   record: {topics: [gen/out]}   # what --record writes (default: every topic)
//   server: {listen: "127.0.0.1:8765", topics: [...]}
//   nodes:
//     gen:  {kind: basic.signal, params: {shape: sine, amplitude: "${amplitude}"}}
//     gain: {kind: basic.gain, params: {gain: 2}, inputs: {in: gen/out},
//            on_error: skip}
//     slow: {kind: basic.gain, inputs: {in: {from: gen/out, queue: {size: 4, policy: drop_oldest}}}}
//
// load_pipeline() reads the file and applies `--set` overrides and `${NAME}` arguments;
// it reports problems into Diagnostics with their YAML position rather than stopping at
// the first. build_graph() (graph.hpp) then checks the nodes against the plugins.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "tipcast/diagnostics.hpp"
#include "tipcast/sdk/node.hpp"

namespace tipcast {

enum class ClockMode : std::uint8_t { fast, realtime };
enum class ErrorPolicy : std::uint8_t { stop, skip };

struct ParamEntry {
  std::string name;
  YAML::Node value;  ///< after argument substitution
  SourcePos pos;
  bool from_override = false;  ///< set by --set
  /// The value (or its start) came from the command line: `--set NODE.PARAM`, or a value
  /// starting with `${NAME}` where `--set args.NAME` gave NAME. A relative path in it is
  /// relative to the current directory (ParamSpec::path).
  bool value_from_command_line = false;
  bool unresolved = false;     ///< its ${NAME} could not be substituted (reported): value unknown
};

struct InputEntry {
  std::string port;
  std::string topic;  ///< "NODE/OUTPUT"
  SourcePos pos;
  std::optional<std::size_t> queue_size;
  std::optional<QueuePolicy> policy;
};

struct NodeConfig {
  std::string name;
  std::string kind;
  SourcePos pos;       ///< the node's key
  SourcePos kind_pos;  ///< its `kind:` value
  std::vector<ParamEntry> params;
  std::vector<InputEntry> inputs;
  ErrorPolicy on_error = ErrorPolicy::stop;
  // What the parser refused (and reported), so that the graph's checks do not report its
  // consequences again: a `params:` that is not a map (required parameters unknown), an
  // `inputs:` that is not a map, and the ports whose entries were malformed.
  bool params_refused = false;
  bool inputs_refused = false;
  std::vector<std::string> refused_inputs;
};

struct PipelineConfig {
  std::string file;  ///< as given
  std::string dir;   ///< directory of the file
  std::string name;
  ClockMode clock = ClockMode::fast;
  double duration_s = 10.0;
  std::uint64_t seed = 1;
  std::vector<std::string> plugin_paths;  ///< resolved against dir
  std::vector<SourcePos> plugin_path_pos;  ///< where each plugin_path entry is written
  std::vector<NodeConfig> nodes;
  std::vector<std::string> record_topics;  ///< empty: every topic
  std::vector<SourcePos> record_topic_pos; ///< where each record.topics entry is written
  YAML::Node server;                       ///< the `server:` block, read by the server
  YAML::Node args;                         ///< final argument values
};

/// One `--set KEY=VALUE`.
struct Override {
  std::string key;
  std::string value;
};

/// Parses "KEY=VALUE"; returns nothing when there is no '=' or the key is empty.
std::optional<Override> parse_override(const std::string& text);

/// Reads a pipeline file. Problems go to `diags`; what could be read is returned with
/// them (a refused entry left out, or marked as refused), so that the graph can still be
/// checked and every problem reported at once.
PipelineConfig load_pipeline(const std::string& file, const std::vector<Override>& overrides, Diagnostics& diags);

/// Same, from YAML text (for tests and fuzzing); `file` names it in diagnostics.
PipelineConfig parse_pipeline(const std::string& text, const std::string& file, const std::vector<Override>& overrides,
                              Diagnostics& diags);

/// Converts a YAML scalar or sequence to a value of the schema's type; returns the
/// reason when it cannot.
std::optional<std::string> yaml_to_param_value(const ParamSpec& spec, const YAML::Node& node, ParamValue& out);

}  // namespace tipcast
