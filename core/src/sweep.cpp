#include "tipcast/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "tipcast/message_codec.hpp"

namespace tipcast {

double EvalMetrics::skill() const {
  return rms_truth_m > 0 ? rmse_m / rms_truth_m : std::numeric_limits<double>::quiet_NaN();
}

EvalMetrics eval_metrics_from_json(const nlohmann::json& j) {
  EvalMetrics m;
  if (!j.is_object()) return m;
  m.rmse_m = j.value("rmse_m", 0.0);
  m.max_abs_m = j.value("max_abs_m", 0.0);
  m.n = j.value("n", std::int64_t{0});
  m.rms_truth_m = j.value("rms_truth_m", 0.0);
  m.unit = j.value("unit", std::string("m"));
  if (j.contains("coverage_95") && j["coverage_95"].is_number()) m.coverage_95 = j["coverage_95"].get<double>();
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

SourcePos pos_of(const std::string& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return {file, m.line + 1, m.column + 1};
}

/// A case's value as --set takes it: a scalar as written, a list or map as flow YAML.
std::string set_value_text(const YAML::Node& v) {
  if (v.IsScalar()) return v.Scalar();
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << v;
  return e.c_str();
}

bool leading_case_column(const std::vector<SweepRun>& runs) {
  return std::any_of(runs.begin(), runs.end(), [](const SweepRun& r) { return !r.case_name.empty(); });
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

std::vector<SweepCase> load_sweep_cases(const std::string& file, Diagnostics& diags) {
  std::ifstream in(file);
  if (!in) {
    diags.error({file, 0, 0}, "cannot read the cases file");
    return {};
  }
  std::stringstream text;
  text << in.rdbuf();
  return parse_sweep_cases(text.str(), file, diags);
}

std::vector<SweepCase> parse_sweep_cases(const std::string& text, const std::string& file, Diagnostics& diags) {
  std::vector<SweepCase> out;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    diags.error({file, e.mark.line + 1, e.mark.column + 1}, "not YAML: " + e.msg);
    return out;
  }
  if (!root.IsSequence()) {
    diags.error(root ? pos_of(file, root) : SourcePos{file, 1, 1},
                "a cases file is a list of {name: NAME, set: {KEY: VALUE, ...}}");
    return out;
  }
  if (root.size() == 0) diags.error(pos_of(file, root), "the cases file has no cases");
  std::map<std::string, int> line_of_name;
  for (const auto& item : root) {
    if (!item.IsMap()) {
      diags.error(pos_of(file, item), "a case is a map {name: NAME, set: {KEY: VALUE, ...}}");
      continue;
    }
    SweepCase c;
    c.pos = pos_of(file, item);
    bool ok = true;
    for (const auto& kv : item) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
      if (key != "name" && key != "set") {
        diags.error(pos_of(file, kv.first), "unknown entry '" + key + "' in a case (name, set)");
        ok = false;
      }
    }
    const YAML::Node name = item["name"];
    if (!name || !name.IsScalar() || name.Scalar().empty()) {
      diags.error(name ? pos_of(file, name) : c.pos, "a case needs a name");
      ok = false;
    } else {
      c.name = name.Scalar();
      c.pos = pos_of(file, name);
      if (auto [it, fresh] = line_of_name.emplace(c.name, c.pos.line); !fresh) {
        diags.error(c.pos, "duplicate case name '" + c.name + "' (first at line " + std::to_string(it->second) + ")");
        ok = false;
      }
    }
    const YAML::Node set = item["set"];
    if (set && !set.IsNull() && !set.IsMap()) {
      diags.error(pos_of(file, set), "a case's 'set' is a map of KEY: VALUE");
      ok = false;
    } else if (set && set.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : set) {
        const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
        const SourcePos at = pos_of(file, kv.first);
        const auto dot = key.find('.');
        if (dot == std::string::npos || dot == 0 || dot + 1 == key.size()) {
          diags.error(at, "set '" + key + "': expected NODE.PARAM or args.NAME");
          ok = false;
          continue;
        }
        if (!seen.insert(key).second) {
          diags.error(at, "set '" + key + "' is given twice in case '" + c.name + "'");
          ok = false;
          continue;
        }
        if (!kv.second || kv.second.IsNull()) {
          diags.error(at, "set '" + key + "' has no value");
          ok = false;
          continue;
        }
        c.sets.push_back(key + "=" + set_value_text(kv.second));
        c.set_pos.push_back(at);
      }
    }
    if (ok) out.push_back(std::move(c));
  }
  return out;
}

std::string sweep_summary_csv(const std::vector<GridAxis>& axes, const std::vector<SweepRun>& runs) {
  std::string out;
  const bool cases = leading_case_column(runs);
  if (cases) out += "case,";
  for (const auto& a : axes) out += csv_field(a.key) + ",";
  out += "eval,rmse_m,max_abs_m,n,rms_truth_m,status\n";
  for (const auto& r : runs) {
    std::string prefix = cases ? csv_field(r.case_name) + "," : "";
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
  const bool cases = leading_case_column(runs);
  if (cases) {
    out += " case |";
    rule += " --- |";
  }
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
    if (cases) out += " " + r.case_name + " |";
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
  for (std::size_t i = 1; i < axes.size() + (cases ? 1 : 0); ++i) out += " |";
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
  const auto dist = sweep_distribution(axes, runs);
  if (dist.empty()) return out;
  out += "\n## Distribution over the runs\n\n"
         "Skill is RMSE / RMS of the truth over the same samples (1 is what always predicting zero scores); "
         "p90 is linear between order statistics; coverage is the share of truths inside the prediction's "
         "95 % interval (prediction eval nodes only). Also in distribution.csv.\n\n"
         "| eval | runs | median skill | p90 skill | worst skill | worst run | median coverage | lowest coverage |\n"
         "| --- | ---: | ---: | ---: | ---: | --- | ---: | ---: |\n";
  auto fixed = [](double v, const char* fmt) {
    char buf[32];
    std::snprintf(buf, sizeof buf, fmt, v);
    return std::string(buf);
  };
  auto percent = [&](const std::optional<double>& v) { return v ? fixed(*v * 100, "%.1f %%") : std::string("-"); };
  for (const auto& d : dist) {
    out += "| " + d.eval + " | " + std::to_string(d.runs) + (d.dropped ? " (+" + std::to_string(d.dropped) + " dropped)" : "");
    if (d.runs == 0) {
      out += " | - | - | - | - | - | - |\n";
      continue;
    }
    out += " | " + fixed(d.skill_median, "%.3f") + " | " + fixed(d.skill_p90, "%.3f") + " | " +
           fixed(d.skill_worst, "%.3f") + " | " + d.worst_run + " | " + percent(d.coverage_median) + " | " +
           percent(d.coverage_min) + " |\n";
  }
  return out;
}

namespace {

/// Linear between order statistics of sorted `v` (numpy's default): q in [0, 1].
double quantile(const std::vector<double>& v, double q) {
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - static_cast<double>(lo));
}

std::string run_label(const std::vector<GridAxis>& axes, const SweepRun& r) {
  std::string out = r.case_name;
  for (std::size_t a = 0; a < axes.size() && a < r.values.size(); ++a) {
    out += (out.empty() ? "" : " ") + axes[a].key + "=" + r.values[a];
  }
  return out;
}

}  // namespace

std::vector<SweepDistribution> sweep_distribution(const std::vector<GridAxis>& axes, const std::vector<SweepRun>& runs) {
  std::vector<SweepDistribution> out;
  for (const auto& e : eval_names(runs)) {
    SweepDistribution d;
    d.eval = e;
    std::vector<double> skills, coverages;
    for (const auto& r : runs) {
      const auto it = r.metrics.find(e);
      const double skill = r.ok && it != r.metrics.end() ? it->second.skill() : std::nan("");
      if (!std::isfinite(skill)) {
        ++d.dropped;
        continue;
      }
      if (skills.empty() || skill > d.skill_worst) {
        d.skill_worst = skill;
        d.worst_run = run_label(axes, r);
      }
      skills.push_back(skill);
      if (it->second.coverage_95) coverages.push_back(*it->second.coverage_95);
    }
    d.runs = skills.size();
    if (!skills.empty()) {
      std::sort(skills.begin(), skills.end());
      d.skill_median = quantile(skills, 0.5);
      d.skill_p90 = quantile(skills, 0.9);
    }
    if (!coverages.empty()) {
      std::sort(coverages.begin(), coverages.end());
      d.coverage_median = quantile(coverages, 0.5);
      d.coverage_min = coverages.front();
    }
    out.push_back(std::move(d));
  }
  return out;
}

std::string sweep_distribution_csv(const std::vector<SweepDistribution>& dist) {
  std::string out = "eval,runs,dropped,skill_median,skill_p90,skill_worst,worst_run,coverage_95_median,coverage_95_min\n";
  auto opt = [](const std::optional<double>& v) { return v ? format_double(*v) : std::string(); };
  for (const auto& d : dist) {
    out += csv_field(d.eval) + "," + std::to_string(d.runs) + "," + std::to_string(d.dropped) + ",";
    if (d.runs) {
      out += format_double(d.skill_median) + "," + format_double(d.skill_p90) + "," + format_double(d.skill_worst) + ",";
    } else {
      out += ",,,";
    }
    out += csv_field(d.worst_run) + "," + opt(d.coverage_median) + "," + opt(d.coverage_min) + "\n";
  }
  return out;
}

}  // namespace tipcast
