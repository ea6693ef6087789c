#include "tipcast/sweep.hpp"

#include <cstdio>
#include <set>

#include "tipcast/message_codec.hpp"

namespace tipcast {

EvalMetrics eval_metrics_from_json(const nlohmann::json& j) {
  EvalMetrics m;
  if (!j.is_object()) return m;
  m.rmse_m = j.value("rmse_m", 0.0);
  m.max_abs_m = j.value("max_abs_m", 0.0);
  m.n = j.value("n", std::int64_t{0});
  m.rms_truth_m = j.value("rms_truth_m", 0.0);
  m.unit = j.value("unit", std::string("m"));
  return m;
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c == '\n' ? ' ' : c;
  }
  return out + "\"";
}

std::string mm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", metres * 1e3);
  return buf;
}

std::vector<std::string> eval_names(const std::vector<SweepRun>& runs) {
  std::set<std::string> names;
  for (const auto& r : runs) {
    for (const auto& [name, m] : r.metrics) names.insert(name);
  }
  return {names.begin(), names.end()};
}

}  // namespace

std::optional<std::string> parse_grid_axis(const std::string& text, GridAxis& out) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return "--grid '" + text + "': expected KEY=V1,V2,...";
  out.key = text.substr(0, eq);
  out.values.clear();
  std::string rest = text.substr(eq + 1);
  std::size_t start = 0;
  while (true) {
    const auto comma = rest.find(',', start);
    const std::string v = rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (v.empty()) return "--grid '" + text + "': empty value";
    out.values.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return std::nullopt;
}

std::vector<std::vector<std::string>> grid_combinations(const std::vector<GridAxis>& axes) {
  std::vector<std::vector<std::string>> out{{}};
  for (const auto& axis : axes) {
    std::vector<std::vector<std::string>> next;
    for (const auto& prefix : out) {
      for (const auto& v : axis.values) {
        auto combo = prefix;
        combo.push_back(v);
        next.push_back(std::move(combo));
      }
    }
    out = std::move(next);
  }
  return out;
}

std::string sweep_summary_csv(const std::vector<GridAxis>& axes, const std::vector<SweepRun>& runs) {
  std::string out;
  for (const auto& a : axes) out += csv_field(a.key) + ",";
  out += "eval,rmse_m,max_abs_m,n,rms_truth_m,status\n";
  for (const auto& r : runs) {
    std::string prefix;
    for (const auto& v : r.values) prefix += csv_field(v) + ",";
    if (!r.ok || r.metrics.empty()) {
      out += prefix + ",,,,," + csv_field(r.ok ? "ok (no eval nodes)" : "failed: " + r.error) + "\n";
      continue;
    }
    for (const auto& [name, m] : r.metrics) {
      out += prefix + csv_field(name) + "," + format_double(m.rmse_m) + "," + format_double(m.max_abs_m) + "," +
             std::to_string(m.n) + "," + format_double(m.rms_truth_m) + ",ok\n";
    }
  }
  return out;
}

std::string sweep_summary_markdown(const std::string& title, const std::vector<GridAxis>& axes,
                                   const std::vector<SweepRun>& runs) {
  const auto evals = eval_names(runs);
  std::string out = "# " + title + "\n\nRMSE and maximum absolute error of each eval node, in mm.\n\n|";
  std::string rule = "|";
  for (const auto& a : axes) {
    out += " " + a.key + " |";
    rule += " --- |";
  }
  for (const auto& e : evals) {
    out += " " + e + " RMSE (mm) | " + e + " max (mm) |";
    rule += " ---: | ---: |";
  }
  out += "\n" + rule + "\n";
  std::map<std::string, std::pair<double, int>> sums;
  for (const auto& r : runs) {
    out += "|";
    for (const auto& v : r.values) out += " " + v + " |";
    for (const auto& e : evals) {
      auto it = r.metrics.find(e);
      if (!r.ok) {
        out += " failed | |";
      } else if (it == r.metrics.end()) {
        out += " - | - |";
      } else {
        out.append(" ").append(mm(it->second.rmse_m)).append(" | ").append(mm(it->second.max_abs_m)).append(" |");
        sums[e].first += it->second.rmse_m;
        sums[e].second += 1;
      }
    }
    out += "\n";
  }
  out += "| **mean RMSE** |";
  for (std::size_t i = 1; i < axes.size(); ++i) out += " |";
  for (const auto& e : evals) {
    const auto& [sum, n] = sums[e];
    out.append(n ? " **" + mm(sum / n) + "** | |" : std::string(" - | |"));
  }
  out += "\n";
  std::size_t failed = 0;
  for (const auto& r : runs) failed += r.ok ? 0 : 1;
  if (failed) {
    out.append("\n").append(std::to_string(failed)).append(" of ").append(std::to_string(runs.size()));
    out.append(" runs failed; see summary.csv.\n");
  }
  return out;
}

}  // namespace tipcast
