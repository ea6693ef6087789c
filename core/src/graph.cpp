#include "tipcast/graph.hpp"

#include <algorithm>
#include <map>
#include <set>

namespace tipcast {

namespace {

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none" : out;
}

template <class Specs>
std::vector<std::string> names_of(const Specs& specs) {
  std::vector<std::string> out;
  for (const auto& s : specs) out.push_back(s.name);
  return out;
}

std::string suggestion(std::string_view wanted, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, wanted.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(wanted, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best.empty() ? std::string() : "; did you mean '" + best + "'?";
}

/// Assigns the pipeline's values; returns the names it gave.
std::set<std::string> assign_params(GraphNode& g, const NodeConfig& nc, Diagnostics& diags) {
  for (const ParamSpec& spec : g.spec.params()) g.param_values[spec.name] = spec.default_value;
  std::set<std::string> given;
  for (const ParamEntry& p : nc.params) {
    const ParamSpec* spec = g.spec.find_param(p.name);
    const std::string where = p.from_override ? " (from --set)" : "";
    if (!spec) {
      diags.error(p.pos, "node '" + g.name + "' (" + nc.kind + ") has no parameter '" + p.name + "'" + where +
                             suggestion(p.name, names_of(g.spec.params())));
      continue;
    }
    given.insert(p.name);
    ParamValue value;
    if (auto why = yaml_to_param_value(*spec, p.value, value)) {
      diags.error(p.pos, "parameter '" + g.name + "." + p.name + "' " + *why + where);
      continue;
    }
    if (auto why = check_param_value(*spec, value)) {
      diags.error(p.pos, "parameter '" + g.name + "." + p.name + "' " + *why + where);
      continue;
    }
    value = normalize_param_value(*spec, value);
    spec->assign(value);
    g.param_values[p.name] = std::move(value);
  }
  for (const ParamSpec& spec : g.spec.params()) {
    if (spec.required && !given.count(spec.name)) {
      diags.error(nc.pos, "node '" + g.name + "' (" + nc.kind + ") needs parameter '" + spec.name + "'");
    }
  }
  return given;
}

SourcePos param_pos(const NodeConfig& nc, const std::string& param) {
  for (const auto& p : nc.params) {
    if (p.name == param) return p.pos;
  }
  return nc.pos;
}

}  // namespace

std::uint64_t node_seed(std::uint64_t pipeline_seed, std::string_view node_name) {
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a of the name
  for (unsigned char c : node_name) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  std::uint64_t z = pipeline_seed + 0x9E3779B97F4A7C15ULL * (h | 1);  // splitmix64 finaliser
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

int Graph::find_node(std::string_view name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int Graph::find_topic(std::string_view name) const {
  for (std::size_t i = 0; i < topics.size(); ++i) {
    if (topics[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

Graph build_graph(PipelineConfig config, const PluginRegistry& registry) {
  Diagnostics diags;
  Graph graph;
  graph.topics.push_back(Topic{kEventsTopic, MessageType::event, -1, {}});

  // 1. Instantiate, assign parameters, configure.
  std::vector<const NodeConfig*> node_configs;
  // Outputs are added in configure(), some under topic names of their own (a replay's):
  // references into a node that could not be configured are not reported again.
  std::vector<bool> configured;
  bool configure_failed = false;
  for (const NodeConfig& nc : config.nodes) {
    if (nc.kind.empty()) continue;  // already reported by the parser
    const KindInfo* kind = registry.find(nc.kind);
    if (!kind) {
      std::string msg = "unknown kind '" + nc.kind + "'";
      const auto s = registry.suggest(nc.kind);
      if (!s.empty()) msg += "; did you mean '" + s.front() + "'?";
      diags.error(nc.kind_pos, msg);
      continue;
    }
    GraphNode g;
    g.name = nc.name;
    g.kind = kind;
    g.on_error = nc.on_error;
    g.seed = node_seed(config.seed, nc.name);
    try {
      g.node = registry.create(*kind, g.spec);
    } catch (const std::exception& e) {
      diags.error(nc.kind_pos, "node '" + nc.name + "': cannot create kind '" + nc.kind + "': " + e.what());
      continue;
    }
    const std::size_t before = diags.items().size();
    const std::set<std::string> given = assign_params(g, nc, diags);
    bool is_configured = false;
    if (diags.items().size() == before) {
      ConfigureContext ctx(g.spec, g.name, config.dir, &graph.realtime_speed, &given, &g.param_values);
      try {
        g.node->configure(ctx);
        is_configured = true;
      } catch (const ConfigError& e) {
        diags.error(param_pos(nc, e.param()), "node '" + nc.name + "': " + e.what());
        configure_failed = true;
      } catch (const std::exception& e) {
        diags.error(nc.pos, "node '" + nc.name + "': " + e.what());
        configure_failed = true;
      }
    }
    configured.push_back(is_configured);
    graph.nodes.push_back(std::move(g));
    node_configs.push_back(&nc);
  }

  // 2. Topics, one per output.
  for (std::size_t n = 0; n < graph.nodes.size(); ++n) {
    GraphNode& g = graph.nodes[n];
    for (const OutputSpec& out : g.spec.outputs()) {
      const std::string name = out.topic.empty() ? g.name + "/" + out.name : out.topic;
      if (graph.find_topic(name) >= 0) {
        diags.error(node_configs[n]->pos, "topic '" + name + "' of node '" + g.name + "' is already published");
        g.output_topics.push_back(-1);
        continue;
      }
      g.output_topics.push_back(static_cast<int>(graph.topics.size()));
      graph.topics.push_back(Topic{name, out.type, static_cast<int>(n), {}});
    }
  }

  // 3. Inputs.
  std::set<std::string> all_node_names;
  for (const NodeConfig& nc : config.nodes) all_node_names.insert(nc.name);
  for (std::size_t n = 0; n < graph.nodes.size(); ++n) {
    GraphNode& g = graph.nodes[n];
    const NodeConfig& nc = *node_configs[n];
    g.inputs.resize(g.spec.inputs().size());
    for (std::size_t i = 0; i < g.spec.inputs().size(); ++i) {
      g.inputs[i].queue_size = g.spec.inputs()[i].queue_size;
      g.inputs[i].policy = g.spec.inputs()[i].policy;
    }
    for (const InputEntry& in : nc.inputs) {
      const int port = g.spec.find_input(in.port);
      if (port < 0) {
        diags.error(in.pos, "node '" + g.name + "' (" + nc.kind + ") has no input '" + in.port + "' (inputs: " +
                                join(names_of(g.spec.inputs())) + ")" + suggestion(in.port, names_of(g.spec.inputs())));
        continue;
      }
      const int topic = graph.find_topic(in.topic);
      if (topic < 0) {
        const auto slash = in.topic.rfind('/');
        const std::string src = in.topic.substr(0, slash);
        const std::string out = in.topic.substr(slash + 1);
        const int src_node = graph.find_node(src);
        if (src_node >= 0 && !configured[src_node]) {
          // its outputs are unknown; what stopped it is reported already
        } else if (src_node >= 0) {
          diags.error(in.pos, "node '" + src + "' has no output '" + out + "' (outputs: " +
                                  join(names_of(graph.nodes[src_node].spec.outputs())) + ")" +
                                  suggestion(out, names_of(graph.nodes[src_node].spec.outputs())));
        } else if (!all_node_names.count(src) && !configure_failed) {
          std::vector<std::string> names(all_node_names.begin(), all_node_names.end());
          diags.error(in.pos, "input '" + in.port + "' of node '" + g.name + "' refers to unknown node '" + src + "'" +
                                  suggestion(src, names));
        }  // else: the source node failed to build and was reported already
        continue;
      }
      const MessageType want = g.spec.inputs()[port].type;
      const MessageType have = graph.topics[topic].type;
      if (want != MessageType::any && want != have) {
        diags.error(in.pos, "type mismatch: '" + in.topic + "' is " + std::string(message_type_name(have)) +
                                ", input '" + g.name + "/" + in.port + "' takes " + std::string(message_type_name(want)));
        continue;
      }
      g.inputs[port].topic = topic;
      if (in.queue_size) g.inputs[port].queue_size = *in.queue_size;
      if (in.policy) g.inputs[port].policy = *in.policy;
      graph.topics[topic].subscribers.push_back(Subscriber{static_cast<int>(n), port});
    }
    for (std::size_t i = 0; i < g.spec.inputs().size(); ++i) {
      const auto& spec = g.spec.inputs()[i];
      bool given = false;
      for (const auto& in : nc.inputs) given |= in.port == spec.name;
      if (!spec.optional && !given) {
        diags.error(nc.pos, "input '" + spec.name + "' of node '" + g.name + "' (" + nc.kind + ") is not connected");
      }
    }
  }

  // 4. Topics named by `record: {topics: [...]}` must exist (unless their node failed to build).
  for (std::size_t i = 0; i < config.record_topics.size(); ++i) {
    const std::string& name = config.record_topics[i];
    if (graph.find_topic(name) >= 0) continue;
    const std::string src = name.substr(0, name.rfind('/'));
    const int src_node = graph.find_node(src);
    if (src_node >= 0 ? !configured[src_node] : all_node_names.count(src) || configure_failed) continue;
    std::vector<std::string> names;
    for (const Topic& t : graph.topics) names.push_back(t.name);
    const SourcePos pos = i < config.record_topic_pos.size() ? config.record_topic_pos[i] : SourcePos{config.file, 0, 0};
    diags.error(pos, "record.topics: the pipeline has no topic '" + name + "'" + suggestion(name, names));
  }

  // 5. Cycles: Kahn's algorithm over edges that do not leave a delay node.
  if (diags.empty()) {
    const std::size_t count = graph.nodes.size();
    std::vector<std::set<std::size_t>> next(count);
    std::vector<int> indegree(count, 0);
    for (const Topic& t : graph.topics) {
      if (t.producer < 0) continue;
      if (graph.nodes[t.producer].kind->descriptor->flags & kKindBreaksCycles) continue;
      for (const Subscriber& s : t.subscribers) {
        if (next[t.producer].insert(static_cast<std::size_t>(s.node)).second) ++indegree[s.node];
      }
    }
    std::vector<std::size_t> ready;
    for (std::size_t i = 0; i < count; ++i) {
      if (indegree[i] == 0) ready.push_back(i);
    }
    std::size_t done = 0;
    while (!ready.empty()) {
      const std::size_t n = ready.back();
      ready.pop_back();
      ++done;
      for (std::size_t m : next[n]) {
        if (--indegree[m] == 0) ready.push_back(m);
      }
    }
    if (done < count) {
      std::vector<std::string> in_cycle;
      for (std::size_t i = 0; i < count; ++i) {
        if (indegree[i] > 0) in_cycle.push_back(graph.nodes[i].name);
      }
      std::size_t first = 0;
      for (std::size_t i = 0; i < count; ++i) {
        if (indegree[i] > 0) {
          first = i;
          break;
        }
      }
      diags.error(node_configs[first]->pos, "cycle through nodes " + join(in_cycle) +
                                                " is not broken by a delay node (insert a basic.delay)");
    }
  }

  if (!diags.empty()) throw ConfigurationFailed(std::move(diags));
  graph.config = std::move(config);
  return graph;
}

}  // namespace tipcast
