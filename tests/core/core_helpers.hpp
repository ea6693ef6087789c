// Helpers shared by the core tests: a registry with the in-tree basic, eval and replay
// plugins (plus the core tests' own coretest plugin), and graphs built from YAML text.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "test_support.hpp"
#include "tipcast/graph.hpp"
#include "tipcast/pipeline.hpp"
#include "tipcast/runtime.hpp"

namespace tipcast_core_test {

inline const tipcast::PluginRegistry& registry() {
  // Deliberately leaked: plugins are never unloaded and nodes may outlive a test.
  static const tipcast::PluginRegistry* reg = [] {
    auto* r = new tipcast::PluginRegistry();
    const auto dir = tipcast_test::plugin_dir();
    for (const auto& file : {dir / "libtipcast_basic.so", dir / "libtipcast_eval.so", dir / "libtipcast_replay.so",
                             std::filesystem::path(TIPCAST_CORETEST_PLUGIN)}) {
      if (auto why = r->load(file)) throw std::runtime_error("core test registry: " + *why);
    }
    return r;
  }();
  return *reg;
}

inline tipcast::PipelineConfig parse_ok(const std::string& yaml, const std::vector<tipcast::Override>& overrides = {},
                                        const std::string& file = "test.yaml") {
  tipcast::Diagnostics diags;
  auto config = tipcast::parse_pipeline(yaml, file, overrides, diags);
  if (!diags.empty()) throw tipcast::ConfigurationFailed(diags);
  return config;
}

/// Parses and builds; throws ConfigurationFailed with every diagnostic.
inline tipcast::Graph build(const std::string& yaml, const std::vector<tipcast::Override>& overrides = {},
                            const std::string& file = "test.yaml") {
  return tipcast::build_graph(parse_ok(yaml, overrides, file), registry());
}

/// The diagnostics of a pipeline that must not build (empty when it builds).
inline std::vector<tipcast::Diagnostic> build_errors(const std::string& yaml, const std::string& file = "test.yaml") {
  tipcast::Diagnostics diags;
  auto config = tipcast::parse_pipeline(yaml, file, {}, diags);
  if (!diags.empty()) return diags.items();
  try {
    tipcast::build_graph(std::move(config), registry());
  } catch (const tipcast::ConfigurationFailed& e) {
    return e.diagnostics().items();
  }
  return {};
}

inline const tipcast::NodeStats& stats_of(const tipcast::RunResult& r, const std::string& node) {
  for (const auto& s : r.nodes) {
    if (s.name == node) return s;
  }
  throw std::runtime_error("no stats for node '" + node + "'");
}

inline tipcast::RunOptions fast(double seconds) {
  tipcast::RunOptions o;
  o.clock = tipcast::ClockMode::fast;
  o.duration = tipcast::seconds_to_time(seconds);
  return o;
}

inline tipcast::RunOptions realtime(double seconds) {
  tipcast::RunOptions o = fast(seconds);
  o.clock = tipcast::ClockMode::realtime;
  return o;
}

}  // namespace tipcast_core_test
