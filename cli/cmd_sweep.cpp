// tipcast sweep: every combination of the grids, each in its own `tipcast run` process,
// up to --jobs at a time; then summary.csv and summary.md.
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
    for (const auto& [name, m] : j["metrics"].items()) {
      r.metrics[name] = eval_metrics_from_json(m);
    }
  }
  r.ok = status == 0 && j.is_object();
  if (!r.ok) {
    r.error = j.is_object() && !j.value("error", std::string()).empty() ? j.value("error", std::string())
                                                                        : "exit status " + std::to_string(status);
  }
  return r;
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
  const auto combos = grid_combinations(axes);

  // Validate every combination before starting any run.
  for (const auto& combo : combos) {
    auto sets = args.sets;
    for (std::size_t i = 0; i < axes.size(); ++i) sets.push_back(axes[i].key + "=" + combo[i]);
    if (!load_or_report(args.file, sets)) return kExitBadConfig;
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
    runs[i].values = combos[i];
    ++finished;
    if (!args.quiet) {
      std::string desc;
      for (std::size_t a = 0; a < axes.size(); ++a) desc += " " + axes[a].key + "=" + combos[i][a];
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
      for (const auto& s : args.sets) argv_s.insert(argv_s.end(), {"--set", s});
      for (std::size_t a = 0; a < axes.size(); ++a) argv_s.insert(argv_s.end(), {"--set", axes[a].key + "=" + combos[i][a]});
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
        runs[i].values = combos[i];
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
  std::size_t failed = 0;
  for (const auto& r : runs) failed += r.ok ? 0 : 1;
  std::fprintf(stderr, "[tipcast] sweep: %zu runs, %zu failed; wrote %s/summary.csv and summary.md\n", runs.size(),
               failed, args.out_dir.c_str());
  return failed ? kExitRunFailed : kExitOk;
}

}  // namespace tipcast::cli
