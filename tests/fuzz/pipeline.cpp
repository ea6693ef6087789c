// Target "pipeline": a pipeline file's text through parse_pipeline() and build_graph(), what
// `tipcast validate` and `tipcast run` do (loader.cpp) apart from loading `plugin_path:`
// libraries. The registry holds the in-tree `basic` plugin (loaded once), so graphs of real
// kinds with parameters, queues, types and delay-broken cycles get built.
//
// Input: YAML text. Leading lines "#set KEY=VALUE" (comments to YAML) are also applied as
// `--set KEY=VALUE` overrides.
//
// Properties beyond "no crash":
//   - nothing but ConfigurationFailed leaves the parser and the builder;
//   - every diagnostic has a message and a line inside the text (0 or 1 for the file);
//   - a graph that builds is consistent: topic 0 is runtime/events, every output has its own
//     topic produced by its node, every connected input is bound to an existing topic of its
//     type (or takes any) and is listed among that topic's subscribers, every required
//     input is connected, and queue sizes are at least 1.
#include <algorithm>
#include <string>
#include <vector>

#include "fuzz_target.hpp"
#include "tipcast/graph.hpp"
#include "tipcast/pipeline.hpp"
#include "tipcast/plugin_registry.hpp"

namespace tipcast_fuzz {

namespace {

const tipcast::PluginRegistry& registry() {
  static const tipcast::PluginRegistry* r = [] {
    auto* reg = new tipcast::PluginRegistry();
    const auto error = reg->load(TIPCAST_FUZZ_BASIC_PLUGIN);
    if (error) {
      std::fprintf(stderr, "fuzz pipeline: %s\n", error->c_str());
      std::abort();
    }
    return reg;
  }();
  return *r;
}

void check_diagnostics(const tipcast::Diagnostics& diags, int lines) {
  FUZZ_CHECK(!diags.empty());
  for (const auto& d : diags.items()) {
    FUZZ_CHECK(!d.message.empty());
    FUZZ_CHECK(d.pos.file == "fuzz.yaml");
    FUZZ_CHECK(d.pos.line >= 0 && d.pos.line <= lines + 1);
    FUZZ_CHECK(d.pos.column >= 0);
    FUZZ_CHECK(!d.str().empty());
  }
}

void check_graph(const tipcast::Graph& g) {
  using tipcast::MessageType;
  FUZZ_CHECK(!g.topics.empty() && g.topics[0].name == tipcast::kEventsTopic && g.topics[0].producer == -1);
  const int topics = static_cast<int>(g.topics.size());
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    const tipcast::GraphNode& node = g.nodes[n];
    FUZZ_CHECK(node.node && node.kind);
    FUZZ_CHECK(node.output_topics.size() == node.spec.outputs().size());
    for (std::size_t o = 0; o < node.output_topics.size(); ++o) {
      const int t = node.output_topics[o];
      FUZZ_CHECK(t > 0 && t < topics);
      FUZZ_CHECK(g.topics[t].producer == static_cast<int>(n));
      FUZZ_CHECK(g.topics[t].type == node.spec.outputs()[o].type);
    }
    FUZZ_CHECK(node.inputs.size() == node.spec.inputs().size());
    for (std::size_t i = 0; i < node.inputs.size(); ++i) {
      const tipcast::InputBinding& b = node.inputs[i];
      const tipcast::InputSpec& spec = node.spec.inputs()[i];
      FUZZ_CHECK(b.queue_size >= 1);
      if (b.topic < 0) {
        FUZZ_CHECK(spec.optional);
        continue;
      }
      FUZZ_CHECK(b.topic < topics);
      FUZZ_CHECK(spec.type == MessageType::any || spec.type == g.topics[b.topic].type);
      const auto& subs = g.topics[b.topic].subscribers;
      FUZZ_CHECK(std::count_if(subs.begin(), subs.end(), [&](const tipcast::Subscriber& s) {
                   return s.node == static_cast<int>(n) && s.input == static_cast<int>(i);
                 }) == 1);
    }
  }
  for (const tipcast::Topic& t : g.topics) {
    for (const tipcast::Subscriber& s : t.subscribers) {
      FUZZ_CHECK(s.node >= 0 && s.node < static_cast<int>(g.nodes.size()));
      FUZZ_CHECK(s.input >= 0 && s.input < static_cast<int>(g.nodes[s.node].inputs.size()));
      FUZZ_CHECK(&g.topics[g.nodes[s.node].inputs[s.input].topic] == &t);
    }
  }
  FUZZ_CHECK(g.config.duration_s > 0);
}

}  // namespace

int pipeline(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<tipcast::Override> overrides;
  std::string_view rest = text;
  while (rest.rfind("#set ", 0) == 0) {
    const auto eol = rest.find('\n');
    if (auto o = tipcast::parse_override(std::string(rest.substr(5, eol == std::string_view::npos ? eol : eol - 5)))) {
      overrides.push_back(*o);
    }
    if (eol == std::string_view::npos) break;
    rest.remove_prefix(eol + 1);
  }
  const int lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;

  tipcast::Diagnostics diags;
  tipcast::PipelineConfig config = tipcast::parse_pipeline(text, "fuzz.yaml", overrides, diags);
  // As load_pipeline_graph(): the graph is built even after parse errors (the parser marks
  // what it refused), unless there are no nodes at all.
  if (config.nodes.empty() && !diags.empty()) {
    check_diagnostics(diags, lines);
    return 0;
  }
  const bool parse_errors = !diags.empty();
  try {
    const tipcast::Graph graph = tipcast::build_graph(std::move(config), registry());
    if (parse_errors) {
      check_diagnostics(diags, lines);
    } else {
      check_graph(graph);
    }
  } catch (const tipcast::ConfigurationFailed& e) {
    for (const auto& d : e.diagnostics().items()) diags.error(d.pos, d.message);
    check_diagnostics(diags, lines);
  }
  return 0;
}

}  // namespace tipcast_fuzz
