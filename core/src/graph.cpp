#include "tipcast/graph.hpp"

#include "configure_context.hpp"
#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <variant>

namespace tipcast {

namespace fs = std::filesystem;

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

std::string prefix_of(const std::string& topic) { return topic.substr(0, topic.rfind('/')); }

/// What the nodes that could not be built would have published. An input that depends on
/// them is not an error of its own: what stopped its source is reported already.
struct Unbuilt {
  std::set<std::string> nodes;   ///< names of the nodes that failed (their NODE/... topics)
  std::set<std::string> topics;  ///< topics they name themselves (a replay's `topics`)
  bool any_topic = false;        ///< one of them would publish topics whose names are unknown
};

/// Notes a node that failed to build. Outputs under other names than NODE/OUTPUT are
/// added by configure() from parameters: a node with a `topics` list (a replay) would
/// have published the topics it lists, or, when it lists none (a replay's "every
/// recorded topic" of a recording that could not be read), topics nobody can know.
void note_unbuilt(const NodeConfig& nc, const NodeSpec* spec, Unbuilt& unbuilt) {
  unbuilt.nodes.insert(nc.name);
  const ParamSpec* topics = spec ? spec->find_param("topics") : nullptr;
  if (spec && (!topics || topics->type != ParamType::string_list)) return;
  for (const ParamEntry& p : nc.params) {
    if (p.name != "topics") continue;
    ParamValue value;
    ParamSpec list;
    list.type = ParamType::string_list;
    if (yaml_to_param_value(list, p.value, value)) break;  // unreadable: refused, reported
    const auto& names = std::get<std::vector<std::string>>(value);
    if (names.empty()) break;
    unbuilt.topics.insert(names.begin(), names.end());
    return;
  }
  if (spec) unbuilt.any_topic = true;  // a node of unknown kind publishes under its own name
}

/// Assigns the pipeline's values; returns the names it gave. `complete` is false when a
/// value was refused here or by the parser.
std::set<std::string> assign_params(GraphNode& g, const NodeConfig& nc, Diagnostics& diags, bool& complete) {
  for (const ParamSpec& spec : g.spec.params()) g.param_values[spec.name] = spec.default_value;
  const std::size_t before = diags.items().size();
  complete = !nc.params_refused;
  std::set<std::string> given;
  for (const ParamEntry& p : nc.params) {
    const ParamSpec* spec = g.spec.find_param(p.name);
    const std::string where = p.from_override ? " (from --set)" : "";
    if (!spec) {
      diags.error(p.pos, "node '" + g.name + "' (" + nc.kind + ") has no parameter '" + p.name + "'" + where +
                             did_you_mean(p.name, names_of(g.spec.params())));
      continue;
    }
    given.insert(p.name);
    if (p.unresolved) {  // its ${NAME} is reported; the value is unknown
      complete = false;
      continue;
    }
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
    // A relative path typed on the command line means the current directory, not the
    // pipeline file's folder (which a path written in the file is relative to).
    if (spec->path && p.value_from_command_line) {
      if (auto* text = std::get_if<std::string>(&value); text && !text->empty() && fs::path(*text).is_relative()) {
        *text = (fs::current_path() / *text).lexically_normal().string();
      }
    }
    spec->assign(value);
    g.param_values[p.name] = std::move(value);
  }
  for (const ParamSpec& spec : g.spec.params()) {
    if (spec.required && !given.count(spec.name) && !nc.params_refused) {
      diags.error(nc.pos, "node '" + g.name + "' (" + nc.kind + ") needs parameter '" + spec.name + "'");
    }
  }
  complete = complete && diags.items().size() == before;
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

  // 1. Instantiate, assign parameters, configure. A node that cannot be built is reported
  // and the rest of the graph is still checked, so that every problem shows at once.
  std::vector<const NodeConfig*> node_configs;
  std::vector<bool> configured;            // per graph node: configure() succeeded
  std::vector<const NodeConfig*> uncreated;  // unknown kind, or its factory threw
  Unbuilt unbuilt;
  for (const NodeConfig& nc : config.nodes) {
    if (nc.kind.empty()) {  // already reported by the parser
      note_unbuilt(nc, nullptr, unbuilt);
      continue;
    }
    const KindInfo* kind = registry.find(nc.kind);
    if (!kind) {
      std::string msg = "unknown kind '" + nc.kind + "'";
      const auto s = registry.suggest(nc.kind);
      if (!s.empty()) msg += "; did you mean '" + s.front() + "'?";
      diags.error(nc.kind_pos, msg);
      note_unbuilt(nc, nullptr, unbuilt);
      uncreated.push_back(&nc);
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
      note_unbuilt(nc, nullptr, unbuilt);
      uncreated.push_back(&nc);
      continue;
    }
    bool complete = false;
    const std::set<std::string> given = assign_params(g, nc, diags, complete);
    bool is_configured = false;
    // The parameter structs' validate() decides on the values the node ends up with: those
    // of the file plus what configure() filled in (a preset may complete a combination the
    // file gave only in part). What the file alone breaks is the better report when
    // configure() fails on it.
    const auto report = [&](const FieldProblem& problem) {
      diags.error(param_pos(nc, problem.field), "parameter '" + g.name + "." + problem.field + "' " + problem.message);
    };
    if (complete) {
      const std::optional<FieldProblem> given_problem = g.spec.check_groups(g.param_values);
      SpecConfigureContext ctx(g.spec, g.name, config.dir, &graph.realtime_speed, &given, &g.param_values);
      try {
        g.node->configure(ctx);
        if (auto problem = g.spec.check_groups(g.param_values)) {
          report(*problem);
        } else {
          is_configured = true;
        }
      } catch (const ConfigError& e) {
        if (given_problem) report(*given_problem);
        else diags.error(param_pos(nc, e.param()), "node '" + nc.name + "': " + e.what());
      } catch (const std::exception& e) {
        if (given_problem) report(*given_problem);
        else diags.error(nc.pos, "node '" + nc.name + "': " + e.what());
      }
    }
    if (!is_configured) note_unbuilt(nc, &g.spec, unbuilt);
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

  // 3. References to topics that do not exist. One into a node that failed to build (or
  // a topic it would have published) is a consequence, not reported again; one into a
  // node that is not in the file is, with the closest name. When a failed node would have
  // published topics nobody can name, a reference to an unknown node is reported only
  // where it looks like a typo: close to a name that exists, or to a source that more
  // references use.
  std::set<std::string> all_node_names;
  for (const NodeConfig& nc : config.nodes) all_node_names.insert(nc.name);
  std::map<std::string, int> uses;  // references per source name
  for (const NodeConfig& nc : config.nodes) {
    for (const InputEntry& in : nc.inputs) ++uses[prefix_of(in.topic)];
  }
  for (const std::string& t : config.record_topics) ++uses[prefix_of(t)];
  std::set<std::string> known_topics = unbuilt.topics;
  for (const Topic& t : graph.topics) known_topics.insert(t.name);
  // The message for a reference to `topic` (not among graph.topics), or nothing when it
  // is a consequence of a node that failed to build.
  // `who` names the reference ("input 'in' of node 'gain'").
  const auto missing = [&](const std::string& topic, const std::string& who) -> std::optional<std::string> {
    const std::string src = prefix_of(topic);
    const std::string out = topic.substr(topic.rfind('/') + 1);
    const int src_node = graph.find_node(src);
    if (unbuilt.nodes.count(src) || unbuilt.topics.count(topic)) return std::nullopt;
    if (src_node >= 0) {
      const auto outputs = names_of(graph.nodes[src_node].spec.outputs());
      return "node '" + src + "' has no output '" + out + "' (outputs: " + join(outputs) + ")" +
             did_you_mean(out, outputs);  // the place says which input
    }
    std::set<std::string> sources = all_node_names;
    for (const std::string& t : known_topics) sources.insert(prefix_of(t));
    if (sources.count(src)) {  // a replayed topic's source, but not that topic
      const std::vector<std::string> topics(known_topics.begin(), known_topics.end());
      return who + " refers to unknown topic '" + topic + "'" + did_you_mean(topic, topics);
    }
    if (unbuilt.any_topic) {
      const auto mine = uses.find(src);
      for (const auto& [name, count] : uses) {
        if (mine == uses.end() || count > mine->second) sources.insert(name);
      }
    }
    sources.erase(src);
    const std::string best = closest_name(src, std::vector<std::string>(sources.begin(), sources.end()));
    if (best.empty() && unbuilt.any_topic) return std::nullopt;  // may be one of those topics
    if (best.empty()) return who + " refers to unknown node '" + src + "'";
    // A replayed topic's source is not a node: name the whole topic.
    const bool topic_source = !all_node_names.count(best) && known_topics.count(best + "/" + out);
    const std::string meant = topic_source ? best + "/" + out : best;
    return who + " refers to unknown node '" + src + "'; did you mean '" + meant + "'?";
  };

  // 4. Inputs.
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
                                join(names_of(g.spec.inputs())) + ")" + did_you_mean(in.port, names_of(g.spec.inputs())));
        continue;
      }
      const int topic = graph.find_topic(in.topic);
      if (topic < 0) {
        if (auto why = missing(in.topic, "input '" + in.port + "' of node '" + g.name + "'")) diags.error(in.pos, *why);
        continue;
      }
      const MessageType want = g.spec.inputs()[port].type;
      const MessageType have = graph.topics[topic].type;
      const int producer = graph.topics[topic].producer;
      // Port types may follow parameters: unknown while either node is not configured.
      const bool type_known = configured[n] && (producer < 0 || configured[producer]);
      if (type_known && want != MessageType::any && want != have) {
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
      bool given = nc.inputs_refused;  // what the parser refused is reported already
      for (const auto& in : nc.inputs) given |= in.port == spec.name;
      for (const auto& port : nc.refused_inputs) given |= port == spec.name;
      if (!spec.optional && !given) {
        diags.error(nc.pos, "input '" + spec.name + "' of node '" + g.name + "' (" + nc.kind + ") is not connected");
      }
    }
  }
  // A node that could not be created has no known ports, but what its inputs name must exist.
  for (const NodeConfig* nc : uncreated) {
    for (const InputEntry& in : nc->inputs) {
      if (graph.find_topic(in.topic) >= 0) continue;
      if (auto why = missing(in.topic, "input '" + in.port + "' of node '" + nc->name + "'")) diags.error(in.pos, *why);
    }
  }

  // 5. Topics named by `record: {topics: [...]}` must exist (unless their node failed to build).
  for (std::size_t i = 0; i < config.record_topics.size(); ++i) {
    const std::string& name = config.record_topics[i];
    if (graph.find_topic(name) >= 0) continue;
    if (!missing(name, "record.topics")) continue;
    std::vector<std::string> names;
    for (const Topic& t : graph.topics) names.push_back(t.name);
    const SourcePos pos = i < config.record_topic_pos.size() ? config.record_topic_pos[i] : SourcePos{config.file, 0, 0};
    diags.error(pos, "record.topics: the pipeline has no topic '" + name + "'" + did_you_mean(name, names));
  }

  // 6. Cycles: Kahn's algorithm over edges that do not leave a delay node (the edges
  // found so far: a node that failed to build takes part with what it declared).
  {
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
