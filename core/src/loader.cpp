#include "tipcast/loader.hpp"

#include <algorithm>
#include <filesystem>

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
  Diagnostics diags;
  PipelineConfig config = load_pipeline(file, overrides, diags);
  if (!diags.empty()) throw ConfigurationFailed(sorted(diags));
  auto registry = std::make_shared<PluginRegistry>();
  auto errors = registry->load_default();
  if (!errors.empty()) throw PluginLoadFailed(errors);
  // A pipeline's own plugin_path entries are configuration: report them at their place.
  Diagnostics plugin_diags;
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
    for (const auto& e : more) plugin_diags.error(pos, "plugin_path: " + e);
  }
  if (!plugin_diags.empty()) throw ConfigurationFailed(sorted(plugin_diags));
  try {
    Graph graph = build_graph(std::move(config), *registry);
    return LoadedPipeline{registry, std::move(graph)};
  } catch (const ConfigurationFailed& e) {
    throw ConfigurationFailed(sorted(e.diagnostics()));
  }
}

}  // namespace tipcast
