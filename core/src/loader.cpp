#include "tipcast/loader.hpp"

#include <algorithm>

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
  for (const auto& dir : config.plugin_paths) {
    auto more = std::filesystem::is_directory(dir) ? registry->load_directory(dir)
                                                   : std::vector<std::string>{};
    if (!std::filesystem::is_directory(dir)) {
      if (auto e = registry->load(dir)) more.push_back(*e);
    }
    errors.insert(errors.end(), more.begin(), more.end());
  }
  if (!errors.empty()) throw PluginLoadFailed(errors);
  try {
    Graph graph = build_graph(std::move(config), *registry);
    return LoadedPipeline{registry, std::move(graph)};
  } catch (const ConfigurationFailed& e) {
    throw ConfigurationFailed(sorted(e.diagnostics()));
  }
}

}  // namespace tipcast
