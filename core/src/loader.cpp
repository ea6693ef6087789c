#include "tipcast/loader.hpp"

#include <algorithm>
#include <filesystem>
#include <optional>

namespace tipcast {

namespace {
std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

Diagnostics sorted(const Diagnostics& in) {
  auto items = in.items();
  std::stable_sort(items.begin(), items.end(), [](const Diagnostic& a, const Diagnostic& b) {
    return std::tie(a.pos.line, a.pos.column) < std::tie(b.pos.line, b.pos.column);
  });
  Diagnostics out;
  for (auto& d : items) out.error(d.pos, d.message);
  return out;
}
}  // namespace

PluginLoadFailed::PluginLoadFailed(std::vector<std::string> reasons)
    : std::runtime_error(joined(reasons)), reasons_(std::move(reasons)) {}

std::shared_ptr<PluginRegistry> load_default_plugins() {
  auto registry = std::make_shared<PluginRegistry>();
  auto errors = registry->load_default();
  if (!errors.empty()) throw PluginLoadFailed(errors);
  return registry;
}

LoadedPipeline load_pipeline_graph(const std::string& file, const std::vector<Override>& overrides) {
  // Every problem at once: the graph is checked even when the parser found some (it
  // leaves out or marks what it refused, so that their consequences are not reported).
  Diagnostics diags;
  PipelineConfig config = load_pipeline(file, overrides, diags);
  if (config.nodes.empty() && !diags.empty()) throw ConfigurationFailed(sorted(diags));
  auto registry = std::make_shared<PluginRegistry>();
  auto errors = registry->load_default();
  if (!errors.empty()) {
    if (!diags.empty()) throw ConfigurationFailed(sorted(diags));  // the file's problems first, as before
    throw PluginLoadFailed(errors);
  }
  // A pipeline's own plugin_path entries are configuration: report them at their place.
  // Without them the graph's kinds would be unknown for the wrong reason: stop there.
  bool plugins_refused = false;
  for (std::size_t i = 0; i < config.plugin_paths.size(); ++i) {
    const std::string& dir = config.plugin_paths[i];
    std::vector<std::string> more;
    if (std::filesystem::is_directory(dir)) {
      more = registry->load_directory(dir);
    } else if (!std::filesystem::exists(dir)) {
      more.push_back(dir + ": no such plugin directory or file");
    } else if (auto e = registry->load(dir)) {
      more.push_back(*e);
    }
    const SourcePos pos = i < config.plugin_path_pos.size() ? config.plugin_path_pos[i] : SourcePos{file, 0, 0};
    for (const auto& e : more) diags.error(pos, "plugin_path: " + e);
    plugins_refused |= !more.empty();
  }
  if (plugins_refused) throw ConfigurationFailed(sorted(diags));
  std::optional<Graph> graph;
  try {
    graph = build_graph(std::move(config), *registry);
  } catch (const ConfigurationFailed& e) {
    for (const auto& d : e.diagnostics().items()) diags.error(d.pos, d.message);
  }
  if (!diags.empty()) throw ConfigurationFailed(sorted(diags));
  return LoadedPipeline{registry, std::move(*graph)};
}

}  // namespace tipcast
