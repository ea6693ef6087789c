// The signal tests' pipelines run in-process on a registry with the plugins they need: the
// shared harness's basic, eval and test.sequence plus signal and rig (which the shared
// registry does not load).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

#include "harness.hpp"
#include "test_support.hpp"
#include "tipcast/pipeline.hpp"
#include "tipcast/graph.hpp"
#include "tipcast/plugin_registry.hpp"

namespace signal_test {

inline const tipcast::PluginRegistry& registry() {
  static const tipcast::PluginRegistry* r = [] {
    auto* reg = new tipcast::PluginRegistry();  // leaked: nodes may outlive a static registry
    const auto dir = tipcast_test::plugin_dir();
    for (const auto& file : {dir / "libtipcast_basic.so", dir / "libtipcast_eval.so", dir / "libtipcast_rig.so",
                             dir / "libtipcast_signal.so", std::filesystem::path(SIGNAL_TEST_TESTNODES_PLUGIN)}) {
      if (auto why = reg->load(file)) throw std::runtime_error("signal test registry: " + *why);
    }
    return reg;
  }();
  return *r;
}

inline tipcast_test::Observed run(const std::string& yaml) {
  tipcast::Diagnostics diags;
  tipcast::PipelineConfig config = tipcast::parse_pipeline(yaml, "signal_test.yaml", {}, diags);
  if (!diags.empty()) throw tipcast::ConfigurationFailed(diags);
  tipcast::Graph graph = tipcast::build_graph(std::move(config), registry());
  tipcast::RunOptions options;
  options.clock = tipcast::ClockMode::fast;
  options.duration = tipcast::seconds_to_time(graph.config.duration_s);
  return tipcast_test::run_graph(std::move(graph), options);
}

}  // namespace signal_test
