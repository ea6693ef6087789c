// tipcast sweep: every case of --cases crossed with every combination of the grids, each in
// its own `tipcast run` process, up to --jobs at a time; then summary.csv, summary.md and
// distribution.csv. A run's overrides are its case's, then --set, then its grid values
// (the later wins). Every run's configuration is checked before any starts.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "tipcast/sweep.hpp"

extern char** environ;

namespace tipcast::cli {

namespace fs = std::filesystem;

namespace {

std::string run_name(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run%04zu", i);
  return buf;
}

SweepRun read_run(const std::string& summary_path, int status) {
  SweepRun r;
  std::ifstream in(summary_path);
  nlohmann::json j;
  if (in) {
    try {
      in >> j;
    } catch (const nlohmann::json::exception&) {
      j = nullptr;
    }
  }
  if (j.is_object() && j.contains("metrics")) {
    // Eval nodes' scores only: other nodes report figures of their own (a predictor's
    // guard_fallback_share) that are no error to summarise.
    for (const auto& [name, m] : j["metrics"].items()) {
      if (m.is_object() && m.contains("rmse_m")) r.metrics[name] = eval_metrics_from_json(m);
    }
  }
  r.ok = status == 0 && j.is_object();
  if (!r.ok) {
    r.error = j.is_object() && !j.value("error", std::string()).empty() ? j.value("error", std::string())
                                                                        : "exit status " + std::to_string(status);
  }
  return r;
}

/// Loads the pipeline with `sets` without printing: the problems, empty when it builds;
/// with `bare`, without the pipeline file's FILE:LINE:COL (for a message placed elsewhere).
std::vector<std::string> configuration_problems(const std::string& file, const std::vector<std::string>& sets,
                                                bool bare = false) {
  std::vector<Override> overrides;
  for (const auto& s : sets) {
    auto o = parse_override(s);
    if (!o) return {"'" + s + "': expected KEY=VALUE"};
    overrides.push_back(*o);
  }
  try {
    load_pipeline_graph(file, overrides);
  } catch (const ConfigurationFailed& e) {
    std::vector<std::string> out;
    for (const auto& d : e.diagnostics().items()) out.push_back(bare ? d.message : d.str());
    return out;
  } catch (const PluginLoadFailed& e) {
    return e.reasons();
  }
  return {};
}

/// A case the pipeline refuses: each of its KEY=VALUE that alone is refused, at its line in
/// the cases file; when none is (a combination is), the case's line and every problem.
void report_bad_case(const std::string& cases_file, const std::string& file, const SweepCase& c,
                     const std::vector<std::string>& base_sets, const std::vector<std::string>& problems) {
  bool blamed = false;
  for (std::size_t k = 0; k < c.sets.size(); ++k) {
    auto sets = base_sets;
    sets.push_back(c.sets[k]);
    const auto alone = configuration_problems(file, sets, true);
    for (const auto& p : alone) {
      std::fprintf(stderr, "%s:%d:%d: error: case '%s': %s: %s\n", cases_file.c_str(), c.set_pos[k].line,
                   c.set_pos[k].column, c.name.c_str(), c.sets[k].c_str(), p.c_str());
    }
    blamed = blamed || !alone.empty();
  }
  if (blamed) return;
  std::fprintf(stderr, "%s:%d:%d: error: case '%s': %s refuses its overrides together:\n", cases_file.c_str(),
               c.pos.line, c.pos.column, c.name.c_str(), file.c_str());
  for (const auto& p : problems) std::fprintf(stderr, "%s\n", p.c_str());
}

}  // namespace

int sweep_command(const SweepArgs& args) {
  std::vector<GridAxis> axes;
  for (const auto& g : args.grids) {
    GridAxis axis;
    if (auto why = parse_grid_axis(g, axis)) {
      std::fprintf(stderr, "tipcast: error: %s\n", why->c_str());
      return kExitBadConfig;
    }
    axes.push_back(std::move(axis));
  }
  std::vector<SweepCase> cases;
  if (!args.cases_file.empty()) {
    Diagnostics diags;
    cases = load_sweep_cases(args.cases_file, diags);
    if (!diags.empty()) {
      print_diagnostics(diags);
      return kExitBadConfig;
    }
  }
  if (axes.empty() && cases.empty()) {
    std::fprintf(stderr, "tipcast: error: sweep needs --grid or --cases\n");
    return kExitBadConfig;
  }
  const auto grid = grid_combinations(axes);
  auto grid_sets = [&](const std::vector<std::string>& combo) {
    auto sets = args.sets;
    for (std::size_t i = 0; i < axes.size(); ++i) sets.push_back(axes[i].key + "=" + combo[i]);
    return sets;
  };

  // Validate every combination, and every case with each, before starting any run.
  for (const auto& combo : grid) {
    if (!load_or_report(args.file, grid_sets(combo))) return kExitBadConfig;
  }
  bool bad_case = false;
  for (const auto& c : cases) {
    for (const auto& combo : grid) {
      auto sets = c.sets;
      for (const auto& s : grid_sets(combo)) sets.push_back(s);
      if (const auto problems = configuration_problems(args.file, sets); !problems.empty()) {
        report_bad_case(args.cases_file, args.file, c, grid_sets(combo), problems);
        bad_case = true;
        break;
      }
    }
  }
  if (bad_case) return kExitBadConfig;

  // The runs: each case (or none) crossed with each grid combination, cases slowest.
  struct Planned {
    const SweepCase* c;
    std::vector<std::string> combo;
  };
  std::vector<Planned> combos;
  if (cases.empty()) {
    for (const auto& combo : grid) combos.push_back({nullptr, combo});
  } else {
    for (const auto& c : cases) {
      for (const auto& combo : grid) combos.push_back({&c, combo});
    }
  }

  std::error_code ec;
  fs::create_directories(fs::path(args.out_dir) / "runs", ec);
  if (ec) {
    std::fprintf(stderr, "tipcast: error: %s: cannot create output directory\n", args.out_dir.c_str());
    return kExitRunFailed;
  }
  const std::string self = fs::read_symlink("/proc/self/exe").string();

  std::vector<SweepRun> runs(combos.size());
  std::map<pid_t, std::size_t> running;
  std::size_t next = 0, finished = 0;
  auto reap_one = [&] {
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid <= 0) return;
    const std::size_t i = running.at(pid);
    running.erase(pid);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const std::string base = (fs::path(args.out_dir) / "runs" / run_name(i)).string();
    runs[i] = read_run(base + ".json", code);
    runs[i].values = combos[i].combo;
    if (combos[i].c) runs[i].case_name = combos[i].c->name;
    ++finished;
    if (!args.quiet) {
      std::string desc = combos[i].c ? " " + combos[i].c->name : "";
      for (std::size_t a = 0; a < axes.size(); ++a) desc += " " + axes[a].key + "=" + combos[i].combo[a];
      std::fprintf(stderr, "[tipcast] sweep %zu/%zu%s: %s\n", finished, combos.size(), desc.c_str(),
                   runs[i].ok ? "ok" : ("failed (" + runs[i].error + ", see " + base + ".log)").c_str());
    }
  };
  while (next < combos.size() || !running.empty()) {
    if (next < combos.size() && running.size() < static_cast<std::size_t>(args.jobs)) {
      const std::size_t i = next++;
      const std::string base = (fs::path(args.out_dir) / "runs" / run_name(i)).string();
      std::vector<std::string> argv_s = {self, "run", args.file, "--no-server", "--quiet", "--summary-json",
                                         base + ".json"};
      // Sweeps run on simulated time unless --realtime asks for the wall clock.
      argv_s.push_back(args.realtime ? "--realtime" : "--fast");
      if (args.duration_s) argv_s.insert(argv_s.end(), {"--duration", std::to_string(*args.duration_s)});
      if (combos[i].c) {
        for (const auto& s : combos[i].c->sets) argv_s.insert(argv_s.end(), {"--set", s});
      }
      for (const auto& s : grid_sets(combos[i].combo)) argv_s.insert(argv_s.end(), {"--set", s});
      std::vector<char*> argv;
      for (auto& s : argv_s) argv.push_back(s.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      const std::string log = base + ".log";
      posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
      posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
      pid_t pid = 0;
      const int rc = posix_spawn(&pid, self.c_str(), &actions, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&actions);
      if (rc != 0) {
        runs[i].values = combos[i].combo;
        if (combos[i].c) runs[i].case_name = combos[i].c->name;
        runs[i].ok = false;
        runs[i].error = "cannot start: " + std::string(std::strerror(rc));
        ++finished;
        continue;
      }
      running[pid] = i;
      continue;
    }
    reap_one();
  }

  const std::string title = "tipcast sweep of " + args.file;
  std::ofstream(fs::path(args.out_dir) / "summary.csv") << sweep_summary_csv(axes, runs);
  std::ofstream(fs::path(args.out_dir) / "summary.md") << sweep_summary_markdown(title, axes, runs);
  std::ofstream(fs::path(args.out_dir) / "distribution.csv") << sweep_distribution_csv(sweep_distribution(axes, runs));
  std::size_t failed = 0;
  for (const auto& r : runs) failed += r.ok ? 0 : 1;
  std::fprintf(stderr, "[tipcast] sweep: %zu runs, %zu failed; wrote %s/summary.csv, summary.md and distribution.csv\n",
               runs.size(), failed, args.out_dir.c_str());
  return failed ? kExitRunFailed : kExitOk;
}

}  // namespace tipcast::cli
