// tipcast validate, plugins and graph: tell the user about pipelines and node kinds
// without running anything.
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "configure_context.hpp"  // core/src: the host's ConfigureContext
#include "tipcast/describe_json.hpp"
#include "tipcast/runtime.hpp"
#include "tipcast/message_codec.hpp"

namespace tipcast::cli {

namespace {

nlohmann::json port_json(const std::string& name, MessageType type) {
  return {{"name", name}, {"type", std::string(message_type_name(type))}};
}

/// An input port: its name, type and whether the node runs with it unconnected.
nlohmann::json input_json(const InputSpec& in) {
  nlohmann::json j = port_json(in.name, in.type);
  j["optional"] = in.optional;
  return j;
}

std::string range_text(const ParamSpec& p) {
  if (!p.choices.empty()) {
    std::string out = "{";
    for (std::size_t i = 0; i < p.choices.size(); ++i) out.append(i ? "|" : "").append(p.choices[i]);
    return out.append("}");
  }
  if (!p.min && !p.max) return "";
  std::string out = "[";
  out.append(p.min ? format_double(*p.min) : std::string("-inf")).append(", ");
  return out.append(p.max ? format_double(*p.max) : std::string("inf")).append("]");
}

}  // namespace

std::optional<std::vector<Override>> parse_sets(const std::vector<std::string>& sets) {
  std::vector<Override> out;
  for (const auto& s : sets) {
    auto o = parse_override(s);
    if (!o) {
      std::fprintf(stderr, "tipcast: error: --set '%s': expected KEY=VALUE\n", s.c_str());
      return std::nullopt;
    }
    out.push_back(*o);
  }
  return out;
}

void print_diagnostics(const Diagnostics& diags) {
  for (const auto& d : diags.items()) std::fprintf(stderr, "%s\n", d.str().c_str());
}

std::optional<LoadedPipeline> load_or_report(const std::string& file, const std::vector<std::string>& sets) {
  auto overrides = parse_sets(sets);
  if (!overrides) return std::nullopt;
  try {
    return load_pipeline_graph(file, *overrides);
  } catch (const ConfigurationFailed& e) {
    print_diagnostics(e.diagnostics());
  } catch (const PluginLoadFailed& e) {
    for (const auto& r : e.reasons()) std::fprintf(stderr, "tipcast: error: %s\n", r.c_str());
  }
  return std::nullopt;
}

int validate_command(const std::string& file, const std::vector<std::string>& sets) {
  auto loaded = load_or_report(file, sets);
  if (!loaded) return kExitBadConfig;
  // What `run` would refuse with the file's own clock (a device node on `clock: fast`).
  RunOptions as_written;
  as_written.clock = loaded->graph.config.clock;
  if (const Diagnostics refused = check_run(loaded->graph, as_written); !refused.empty()) {
    print_diagnostics(refused);
    return kExitBadConfig;
  }
  std::printf("%s: ok (%zu nodes, %zu topics)\n", file.c_str(), loaded->graph.nodes.size(),
              loaded->graph.topics.size());
  return kExitOk;
}

int plugins_command(bool json, const std::string& only_kind) {
  std::shared_ptr<PluginRegistry> registry;
  try {
    registry = load_default_plugins();
  } catch (const PluginLoadFailed& e) {
    for (const auto& r : e.reasons()) std::fprintf(stderr, "tipcast: error: %s\n", r.c_str());
    return kExitBadConfig;
  }
  if (!only_kind.empty() && registry->find(only_kind) == nullptr) {
    const auto near = registry->suggest(only_kind);
    std::fprintf(stderr, "tipcast: error: no node kind '%s'%s (tipcast plugins lists them all)\n", only_kind.c_str(),
                 near.empty() ? "" : ("; did you mean '" + near.front() + "'?").c_str());
    return kExitBadConfig;
  }
  nlohmann::json kinds = nlohmann::json::array();
  for (const KindInfo* k : registry->kinds()) {
    if (!only_kind.empty() && only_kind != k->descriptor->kind) continue;
    NodeSpec spec;
    auto node = registry->create(*k, spec);
    // Some kinds add their outputs (and set their input types) in configure(), from their
    // parameters: show them as they are with the defaults.
    try {
      SpecConfigureContext ctx(spec, k->descriptor->kind, ".");
      node->configure(ctx);
    } catch (const std::exception&) {
      // No usable default (replay.recording needs a recording): the ports as declared.
    }
    nlohmann::json inputs = nlohmann::json::array(), outputs = nlohmann::json::array(), params = nlohmann::json::array();
    for (const auto& in : spec.inputs()) inputs.push_back(input_json(in));
    for (const auto& out : spec.outputs()) outputs.push_back(port_json(out.name, out.type));
    for (const auto& p : spec.params()) {
      params.push_back(param_spec_to_json(p));
    }
    if (json) {
      kinds.push_back({{"kind", k->descriptor->kind},
                       {"plugin", k->plugin},
                       {"version", k->version},
                       {"file", k->file},
                       {"description", k->descriptor->description ? k->descriptor->description : ""},
                       {"source", spec.is_source()},
                       {"inputs", inputs},
                       {"outputs", outputs},
                       {"params", params}});
      continue;
    }
    std::printf("%s\n  %s\n  plugin %s %s (%s)\n", k->descriptor->kind,
                k->descriptor->description ? k->descriptor->description : "", k->plugin.c_str(), k->version.c_str(),
                k->file.c_str());
    if (spec.is_source()) std::printf("  source: wakes itself from t = 0\n");
    for (const auto& in : spec.inputs()) {
      std::printf("  in   %-14s %-10s%s %s\n", in.name.c_str(), std::string(message_type_name(in.type)).c_str(),
                  in.optional ? " (optional)" : "", in.description.c_str());
    }
    for (const auto& out : spec.outputs()) {
      std::printf("  out  %-14s %-10s %s\n", out.name.c_str(), std::string(message_type_name(out.type)).c_str(),
                  out.description.c_str());
    }
    for (const auto& p : spec.params()) {
      std::printf("  param %-13s %-9s default %s %s%s%s\n        %s\n", p.name.c_str(),
                  std::string(param_type_name(p.type)).c_str(), param_value_text(p.default_value).c_str(),
                  range_text(p).c_str(), p.unit.empty() ? "" : (" " + p.unit).c_str(),
                  p.runtime ? "  [runtime]" : "", p.description.c_str());
    }
    std::printf("\n");
  }
  if (json) std::printf("%s\n", nlohmann::json{{"kinds", kinds}}.dump(2).c_str());
  return kExitOk;
}

int graph_command(const std::string& file, const std::vector<std::string>& sets, bool dot) {
  auto loaded = load_or_report(file, sets);
  if (!loaded) return kExitBadConfig;
  const Graph& g = loaded->graph;
  if (dot) {
    std::printf("digraph \"%s\" {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n", g.config.name.c_str());
    for (const auto& n : g.nodes) {
      std::printf("  \"%s\" [label=\"%s\\n%s\"];\n", n.name.c_str(), n.name.c_str(), n.kind->descriptor->kind);
    }
    for (const auto& t : g.topics) {
      if (t.producer < 0) continue;
      for (const auto& s : t.subscribers) {
        const std::string port = g.nodes[s.node].spec.inputs()[s.input].name;
        std::printf("  \"%s\" -> \"%s\" [label=\"%s -> %s\\n%s\"];\n", g.nodes[t.producer].name.c_str(),
                    g.nodes[s.node].name.c_str(), t.name.c_str(), port.c_str(),
                    std::string(message_type_name(t.type)).c_str());
      }
    }
    std::printf("}\n");
    return kExitOk;
  }
  std::printf("pipeline %s (%s clock, %s s, seed %llu)\n", g.config.name.c_str(),
              g.config.clock == ClockMode::fast ? "fast" : "realtime", format_double(g.config.duration_s).c_str(),
              static_cast<unsigned long long>(g.config.seed));
  for (const auto& n : g.nodes) {
    std::printf("%s (%s)\n", n.name.c_str(), n.kind->descriptor->kind);
    for (std::size_t i = 0; i < n.inputs.size(); ++i) {
      const auto& in = n.spec.inputs()[i];
      std::printf("  in  %-12s <- %s\n", in.name.c_str(),
                  n.inputs[i].topic >= 0 ? g.topics[n.inputs[i].topic].name.c_str() : "(unconnected)");
    }
    for (std::size_t i = 0; i < n.output_topics.size(); ++i) {
      const auto& t = g.topics[n.output_topics[i]];
      std::printf("  out %-12s -> %s (%s, %zu readers)\n", n.spec.outputs()[i].name.c_str(), t.name.c_str(),
                  std::string(message_type_name(t.type)).c_str(), t.subscribers.size());
    }
  }
  return kExitOk;
}

}  // namespace tipcast::cli
