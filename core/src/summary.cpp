#include "tipcast/summary.hpp"

#include "tipcast/describe_json.hpp"

namespace tipcast {

nlohmann::json run_summary_json(const Graph& graph, const RunResult& result) {
  const double sim_s = time_to_seconds(result.sim_end);
  nlohmann::json nodes = nlohmann::json::object();
  for (const NodeStats& s : result.nodes) {
    nodes[s.name] = node_stats_to_json(s);
  }
  nlohmann::json metrics = nlohmann::json::object();
  for (const auto& [name, m] : result.metrics) metrics[name] = m;
  return {{"pipeline", graph.config.name},
          {"sim_duration_s", sim_s},
          {"wall_s", result.wall_s},
          {"realtime_factor", result.wall_s > 0 ? sim_s / result.wall_s : 0.0},
          {"nodes", nodes},
          {"metrics", metrics},
          {"ok", result.ok},
          {"error", result.error},
          {"interrupted", result.interrupted},
          {"max_lateness_s", result.max_lateness_s},
          {"mean_lateness_s", result.mean_lateness_s},
          {"late_events", result.late_events},
          {"busiest_node", result.busiest_node},
          {"busiest_share", result.busiest_share},
          {"warnings", result.warnings},
          {"skipped_faults", result.skipped_faults},
          {"devices_never_opened", result.devices_never_opened}};
}

}  // namespace tipcast
