#include "tipcast/pipeline.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace tipcast {

namespace fs = std::filesystem;

namespace {

SourcePos pos_of(const std::string& file, const YAML::Node& node) {
  const YAML::Mark m = node.Mark();
  if (m.is_null()) return {file, 0, 0};
  return {file, m.line + 1, m.column + 1};
}

std::string scalar_or_empty(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : std::string(); }

const std::set<std::string> kTopLevelKeys = {"name", "description", "clock", "duration", "seed",
                                              "plugin_path", "args", "nodes", "record", "server"};
const std::set<std::string> kNodeKeys = {"kind", "params", "inputs", "on_error", "description"};

bool valid_node_name(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

/// Replaces ${NAME} in every scalar under `node` with the argument's value.
class ArgSubstituter {
 public:
  ArgSubstituter(const YAML::Node& args, const std::string& file, Diagnostics& diags)
      : args_(args), file_(file), diags_(diags) {}

  /// `--set args.NAME` gave NAME.
  void mark_from_command_line(const std::string& name) { command_line_args_.insert(name); }
  /// A scalar that starts with `${NAME}` of an argument given on the command line.
  bool starts_with_command_line_arg(const YAML::Node& node) const {
    if (!node.IsScalar()) return false;
    const std::string& s = node.Scalar();
    if (s.rfind("${", 0) != 0) return false;
    const auto close = s.find('}');
    return close != std::string::npos && command_line_args_.count(s.substr(2, close - 2)) > 0;
  }

  YAML::Node substitute(const YAML::Node& node) {
    if (node.IsScalar()) return substitute_scalar(node);
    if (node.IsSequence()) {
      YAML::Node out(YAML::NodeType::Sequence);
      for (const auto& e : node) out.push_back(substitute(e));
      return out;
    }
    if (node.IsMap()) {
      YAML::Node out(YAML::NodeType::Map);
      for (const auto& kv : node) out[kv.first] = substitute(kv.second);
      return out;
    }
    return node;
  }

 private:
  YAML::Node substitute_scalar(const YAML::Node& node) {
    const std::string& s = node.Scalar();
    if (s.find("${") == std::string::npos) return node;
    // A value that is exactly one ${NAME} takes the argument's YAML value (number, list...).
    if (s.size() > 3 && s.rfind("${", 0) == 0 && s.back() == '}' && s.find("${", 2) == std::string::npos) {
      const std::string name = s.substr(2, s.size() - 3);
      if (auto arg = lookup(name, node)) return YAML::Clone(*arg);
      return node;
    }
    std::string out;
    std::size_t i = 0;
    while (i < s.size()) {
      const auto start = s.find("${", i);
      if (start == std::string::npos) {
        out += s.substr(i);
        break;
      }
      out += s.substr(i, start - i);
      const auto end = s.find('}', start);
      if (end == std::string::npos) {
        diags_.error(pos_of(file_, node), "unterminated '${' in '" + s + "'");
        return node;
      }
      const std::string name = s.substr(start + 2, end - start - 2);
      if (auto arg = lookup(name, node)) {
        if (!arg->IsScalar()) {
          diags_.error(pos_of(file_, node), "argument '" + name + "' is not a scalar and cannot be part of a string");
          return node;
        }
        out += arg->Scalar();
      }
      i = end + 1;
    }
    return YAML::Node(out);
  }

  std::optional<YAML::Node> lookup(const std::string& name, const YAML::Node& where) {
    if (args_.IsMap() && args_[name]) return args_[name];
    diags_.error(pos_of(file_, where), "undefined argument '${" + name + "}' (define it under 'args:')");
    return std::nullopt;
  }

  const YAML::Node& args_;
  std::set<std::string> command_line_args_;
  const std::string& file_;
  Diagnostics& diags_;
};

YAML::Node parse_override_value(const std::string& text) {
  try {
    YAML::Node n = YAML::Load(text);
    if (n.IsNull() && !text.empty() && text != "~" && text != "null") return YAML::Node(text);
    return n;
  } catch (const YAML::Exception&) {
    return YAML::Node(text);  // not YAML: take it as a plain string
  }
}

template <class T>
bool read_scalar(const YAML::Node& n, T& out) {
  try {
    out = n.as<T>();
    return true;
  } catch (const YAML::Exception&) {
    return false;
  }
}

void parse_inputs(const YAML::Node& inputs, const std::string& file, NodeConfig& node, Diagnostics& diags) {
  if (!inputs.IsMap()) {
    diags.error(pos_of(file, inputs), "'inputs' of node '" + node.name + "' must be a map of PORT: NODE/OUTPUT");
    node.inputs_refused = true;
    return;
  }
  std::set<std::string> seen;
  for (const auto& kv : inputs) {
    InputEntry in;
    in.port = scalar_or_empty(kv.first);
    in.pos = pos_of(file, kv.second);
    if (!seen.insert(in.port).second) {
      diags.error(pos_of(file, kv.first), "input '" + in.port + "' of node '" + node.name + "' is given twice");
      continue;
    }
    const YAML::Node& v = kv.second;
    if (v.IsScalar()) {
      in.topic = v.Scalar();
    } else if (v.IsMap()) {
      for (const auto& f : v) {
        const std::string key = scalar_or_empty(f.first);
        if (key != "from" && key != "queue") {
          diags.error(pos_of(file, f.first), "unknown key '" + key + "' in input '" + in.port + "' (expected from, queue)");
        }
      }
      if (!v["from"] || !v["from"].IsScalar()) {
        diags.error(in.pos, "input '" + in.port + "' of node '" + node.name + "' needs 'from: NODE/OUTPUT'");
        node.refused_inputs.push_back(in.port);
        continue;
      }
      in.topic = v["from"].Scalar();
      in.pos = pos_of(file, v["from"]);
      if (const YAML::Node q = v["queue"]) {
        if (!q.IsMap()) {
          diags.error(pos_of(file, q), "'queue' must be a map {size, policy}");
        } else {
          for (const auto& f : q) {
            const std::string key = scalar_or_empty(f.first);
            if (key != "size" && key != "policy") {
              diags.error(pos_of(file, f.first), "unknown key '" + key + "' in queue (expected size, policy)");
            }
          }
          if (q["size"]) {
            long long size = 0;
            if (!read_scalar(q["size"], size) || size < 1 || size > 10'000'000) {
              diags.error(pos_of(file, q["size"]), "queue size must be an integer from 1 to 10000000");
            } else {
              in.queue_size = static_cast<std::size_t>(size);
            }
          }
          if (q["policy"]) {
            const std::string p = scalar_or_empty(q["policy"]);
            if (p == "block") {
              in.policy = QueuePolicy::block;
            } else if (p == "drop_oldest") {
              in.policy = QueuePolicy::drop_oldest;
            } else {
              diags.error(pos_of(file, q["policy"]), "queue policy must be 'block' or 'drop_oldest', got '" + p + "'");
            }
          }
        }
      }
    } else {
      diags.error(in.pos, "input '" + in.port + "' of node '" + node.name + "' must be NODE/OUTPUT");
      node.refused_inputs.push_back(in.port);
      continue;
    }
    if (in.topic.find('/') == std::string::npos) {
      diags.error(in.pos, "input reference '" + in.topic + "' must be written NODE/OUTPUT");
      node.refused_inputs.push_back(in.port);
      continue;
    }
    node.inputs.push_back(std::move(in));
  }
}

void parse_node(const std::string& name, const YAML::Node& key, const YAML::Node& body, const std::string& file,
                ArgSubstituter& subst, PipelineConfig& config, Diagnostics& diags) {
  NodeConfig node;
  node.name = name;
  node.pos = pos_of(file, key);
  if (!valid_node_name(name)) {
    diags.error(node.pos, "node name '" + name + "' may only use letters, digits, '_' and '-'");
  }
  if (!body.IsMap()) {
    diags.error(pos_of(file, body), "node '" + name + "' must be a map with 'kind'");
    config.nodes.push_back(std::move(node));  // without a kind: known by name, not built
    return;
  }
  for (const auto& kv : body) {
    const std::string k = scalar_or_empty(kv.first);
    if (!kNodeKeys.count(k)) {
      diags.error(pos_of(file, kv.first),
                  "unknown key '" + k + "' in node '" + name + "' (expected kind, params, inputs, on_error)");
    }
  }
  const YAML::Node kind = body["kind"];
  if (!kind || !kind.IsScalar() || kind.Scalar().empty()) {
    diags.error(node.pos, "node '" + name + "' has no 'kind'");
  } else {
    node.kind = kind.Scalar();
    node.kind_pos = pos_of(file, kind);
  }
  if (const YAML::Node params = body["params"]) {
    if (params.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : params) {
        ParamEntry p;
        p.name = scalar_or_empty(kv.first);
        p.pos = pos_of(file, kv.second.IsNull() ? kv.first : kv.second);
        if (!seen.insert(p.name).second) {
          diags.error(pos_of(file, kv.first), "parameter '" + p.name + "' of node '" + name + "' is given twice");
          continue;
        }
        const std::size_t before = diags.items().size();
        p.value = subst.substitute(kv.second);
        p.value_from_command_line = subst.starts_with_command_line_arg(kv.second);
        p.unresolved = diags.items().size() != before;
        node.params.push_back(std::move(p));
      }
    } else if (!params.IsNull()) {
      diags.error(pos_of(file, params), "'params' of node '" + name + "' must be a map");
      node.params_refused = true;
    }
  }
  if (const YAML::Node inputs = body["inputs"]) {
    if (!inputs.IsNull()) parse_inputs(inputs, file, node, diags);
  }
  if (const YAML::Node on_error = body["on_error"]) {
    const std::string v = scalar_or_empty(on_error);
    if (v == "stop") {
      node.on_error = ErrorPolicy::stop;
    } else if (v == "skip") {
      node.on_error = ErrorPolicy::skip;
    } else {
      diags.error(pos_of(file, on_error), "on_error must be 'stop' or 'skip', got '" + v + "'");
    }
  }
  config.nodes.push_back(std::move(node));
}

std::vector<std::string> string_list(const YAML::Node& n, const std::string& file, const std::string& what,
                                     Diagnostics& diags, std::vector<SourcePos>* positions = nullptr) {
  std::vector<std::string> out;
  if (n.IsScalar()) {
    out.push_back(n.Scalar());
    if (positions) positions->push_back(pos_of(file, n));
  } else if (n.IsSequence()) {
    for (const auto& e : n) {
      if (e.IsScalar()) {
        out.push_back(e.Scalar());
        if (positions) positions->push_back(pos_of(file, e));
      } else {
        diags.error(pos_of(file, e), what + " entries must be strings");
      }
    }
  } else if (!n.IsNull()) {
    diags.error(pos_of(file, n), what + " must be a list of strings");
  }
  return out;
}

}  // namespace

std::optional<Override> parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return std::nullopt;
  return Override{text.substr(0, eq), text.substr(eq + 1)};
}

PipelineConfig load_pipeline(const std::string& file, const std::vector<Override>& overrides, Diagnostics& diags) {
  std::error_code ec;
  if (fs::is_directory(file, ec)) {
    diags.error({file, 0, 0}, "cannot read pipeline file: it is a directory");
    return {};
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    diags.error({file, 0, 0}, std::string("cannot open pipeline file: ").append(std::strerror(errno)));
    return {};
  }
  std::stringstream text;
  text << in.rdbuf();
  return parse_pipeline(text.str(), file, overrides, diags);
}

PipelineConfig parse_pipeline(const std::string& text, const std::string& file, const std::vector<Override>& overrides,
                              Diagnostics& diags) {
  PipelineConfig config;
  config.file = file;
  config.dir = fs::path(file).parent_path().string();
  if (config.dir.empty()) config.dir = ".";
  config.name = fs::path(file).stem().string();

  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    diags.error({file, e.mark.line + 1, e.mark.column + 1}, "YAML syntax: " + e.msg);
    return config;
  } catch (const YAML::Exception& e) {
    diags.error({file, 1, 1}, std::string("YAML: ") + e.what());
    return config;
  }
  if (!root.IsMap()) {
    diags.error(root.IsNull() ? SourcePos{file, 1, 1} : pos_of(file, root), "a pipeline file must be a YAML map");
    return config;
  }
  std::set<std::string> seen_top;
  for (const auto& kv : root) {
    const std::string k = scalar_or_empty(kv.first);
    if (!kTopLevelKeys.count(k)) {
      diags.error(pos_of(file, kv.first), "unknown top-level key '" + k +
                                              "' (expected name, clock, duration, seed, plugin_path, args, nodes, "
                                              "record, server)");
    }
    if (!seen_top.insert(k).second) diags.error(pos_of(file, kv.first), "key '" + k + "' is given twice");
  }

  // Arguments first: their values (after --set args.X) feed every ${X}.
  YAML::Node args(YAML::NodeType::Map);
  if (const YAML::Node a = root["args"]) {
    if (a.IsMap()) {
      for (const auto& kv : a) args[scalar_or_empty(kv.first)] = kv.second;
    } else if (!a.IsNull()) {
      diags.error(pos_of(file, a), "'args' must be a map of NAME: default");
    }
  }
  std::vector<const Override*> node_overrides;
  for (const auto& o : overrides) {
    if (o.key.rfind("args.", 0) == 0) {
      const std::string name = o.key.substr(5);
      if (!args[name]) {
        std::vector<std::string> names;
        for (const auto& kv : args) names.push_back(scalar_or_empty(kv.first));
        diags.error(root["args"] ? pos_of(file, root["args"]) : SourcePos{file, 1, 1},
                    "--set " + o.key + ": the pipeline has no argument '" + name + "'" + did_you_mean(name, names));
        continue;
      }
      args[name] = parse_override_value(o.value);
    } else {
      node_overrides.push_back(&o);
    }
  }
  config.args = args;
  ArgSubstituter subst(args, file, diags);
  for (const auto& o : overrides) {
    if (o.key.rfind("args.", 0) == 0) subst.mark_from_command_line(o.key.substr(5));
  }

  if (const YAML::Node n = root["name"]) {
    const YAML::Node v = subst.substitute(n);
    if (v.IsScalar()) {
      config.name = v.Scalar();
    } else {
      diags.error(pos_of(file, n), "'name' must be a string");
    }
  }
  if (const YAML::Node n = root["clock"]) {
    const std::string v = scalar_or_empty(subst.substitute(n));
    if (v == "fast") {
      config.clock = ClockMode::fast;
    } else if (v == "realtime") {
      config.clock = ClockMode::realtime;
    } else {
      diags.error(pos_of(file, n), "clock must be 'fast' or 'realtime', got '" + v + "'");
    }
  }
  if (const YAML::Node n = root["duration"]) {
    double d = 0;
    if (!read_scalar(subst.substitute(n), d) || !(d > 0) || d > 1e7) {
      diags.error(pos_of(file, n), "duration must be a number of seconds above 0");
    } else {
      config.duration_s = d;
    }
  }
  if (const YAML::Node n = root["seed"]) {
    long long s = -1;
    if (!read_scalar(subst.substitute(n), s) || s < 0) {
      diags.error(pos_of(file, n), "seed must be a non-negative integer");
    } else {
      config.seed = static_cast<std::uint64_t>(s);
    }
  }
  if (const YAML::Node n = root["plugin_path"]) {
    for (const auto& p : string_list(n, file, "plugin_path", diags, &config.plugin_path_pos)) {
      const fs::path path(p);
      config.plugin_paths.push_back(path.is_absolute() ? p : (fs::path(config.dir) / path).string());
    }
  }
  if (const YAML::Node n = root["record"]) {
    if (n.IsMap()) {
      for (const auto& kv : n) {
        if (scalar_or_empty(kv.first) != "topics") {
          diags.error(pos_of(file, kv.first), "unknown key '" + scalar_or_empty(kv.first) + "' in record (expected topics)");
        }
      }
      if (n["topics"]) {
        config.record_topics = string_list(n["topics"], file, "record.topics", diags, &config.record_topic_pos);
      }
    } else {
      diags.error(pos_of(file, n), "'record' must be a map {topics: [...]}");
    }
  }
  if (const YAML::Node n = root["server"]) config.server = subst.substitute(n);

  const YAML::Node nodes = root["nodes"];
  if (!nodes || nodes.IsNull()) {
    diags.error({file, 1, 1}, "the pipeline has no 'nodes'");
  } else if (!nodes.IsMap()) {
    diags.error(pos_of(file, nodes), "'nodes' must be a map of NAME: {kind, params, inputs}");
  } else {
    std::set<std::string> names;
    for (const auto& kv : nodes) {
      const std::string name = scalar_or_empty(kv.first);
      if (!names.insert(name).second) {
        diags.error(pos_of(file, kv.first), "duplicate node name '" + name + "'");
        continue;
      }
      parse_node(name, kv.first, kv.second, file, subst, config, diags);
    }
  }

  for (const Override* o : node_overrides) {
    const auto dot = o->key.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == o->key.size()) {
      diags.error({file, 1, 1}, "--set " + o->key + ": expected NODE.PARAM or args.NAME");
      continue;
    }
    const std::string node_name = o->key.substr(0, dot);
    const std::string param = o->key.substr(dot + 1);
    NodeConfig* node = nullptr;
    for (auto& n : config.nodes) {
      if (n.name == node_name) node = &n;
    }
    if (!node) {
      std::vector<std::string> names;
      for (const auto& n : config.nodes) names.push_back(n.name);
      diags.error({file, 1, 1}, "--set " + o->key + ": the pipeline has no node '" + node_name + "'" +
                                    did_you_mean(node_name, names));
      continue;
    }
    ParamEntry entry;
    entry.name = param;
    entry.pos = node->pos;
    entry.from_override = true;
    entry.value_from_command_line = true;
    const std::size_t before = diags.items().size();
    entry.value = subst.substitute(parse_override_value(o->value));
    entry.unresolved = diags.items().size() != before;
    bool replaced = false;
    for (auto& p : node->params) {
      if (p.name == param) {
        entry.pos = p.pos;
        p = entry;
        replaced = true;
      }
    }
    if (!replaced) node->params.push_back(std::move(entry));
  }
  return config;
}

std::optional<std::string> yaml_to_param_value(const ParamSpec& spec, const YAML::Node& node, ParamValue& out) {
  const auto expects = [&] { return "expects " + std::string(param_type_name(spec.type)); };
  if (!node || node.IsNull()) return "has no value";
  try {
    switch (spec.type) {
      case ParamType::boolean: {
        bool b = false;
        if (!node.IsScalar() || !YAML::convert<bool>::decode(node, b)) return expects() + ", got '" + scalar_or_empty(node) + "'";
        out = b;
        return std::nullopt;
      }
      case ParamType::integer: {
        long long v = 0;
        if (!node.IsScalar() || !YAML::convert<long long>::decode(node, v)) {
          return expects() + ", got '" + scalar_or_empty(node) + "'";
        }
        out = static_cast<std::int64_t>(v);
        return std::nullopt;
      }
      case ParamType::number: {
        double v = 0;
        if (!node.IsScalar() || !YAML::convert<double>::decode(node, v)) {
          return expects() + ", got '" + scalar_or_empty(node) + "'";
        }
        out = v;
        return std::nullopt;
      }
      case ParamType::string:
        if (!node.IsScalar()) return expects() + ", got a " + (node.IsMap() ? "map" : "list");
        out = node.Scalar();
        return std::nullopt;
      case ParamType::number_list: {
        std::vector<double> list;
        if (node.IsScalar()) {
          double v = 0;
          if (!YAML::convert<double>::decode(node, v)) return expects() + ", got '" + node.Scalar() + "'";
          list.push_back(v);
        } else if (node.IsSequence()) {
          for (const auto& e : node) {
            double v = 0;
            if (!e.IsScalar() || !YAML::convert<double>::decode(e, v)) return expects() + ", an element is not a number";
            list.push_back(v);
          }
        } else {
          return expects() + ", got a map";
        }
        out = list;
        return std::nullopt;
      }
      case ParamType::string_list: {
        std::vector<std::string> list;
        if (node.IsScalar()) {
          list.push_back(node.Scalar());
        } else if (node.IsSequence()) {
          for (const auto& e : node) {
            if (!e.IsScalar()) return expects() + ", an element is not a string";
            list.push_back(e.Scalar());
          }
        } else {
          return expects() + ", got a map";
        }
        out = list;
        return std::nullopt;
      }
      case ParamType::yaml: {
        YAML::Emitter e;
        e << node;
        out = std::string(e.c_str());
        return std::nullopt;
      }
    }
  } catch (const YAML::Exception& e) {
    return std::string("cannot read value: ") + e.what();
  }
  return "unknown parameter type";
}

}  // namespace tipcast
