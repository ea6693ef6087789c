// Helpers shared by the CLI integration tests: output lines, CSV files, JSON, and the
// small pipelines the tests run.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace cli_test {

using namespace tipcast_test;
namespace fs = std::filesystem;

/// Splits text into lines (without their '\n'); a last line without '\n' counts too.
inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const auto nl = text.find('\n', start);
    if (nl == std::string::npos) {
      out.push_back(text.substr(start));
      break;
    }
    out.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  return out;
}

/// One CSV line split on commas, honouring double quotes ("" inside quotes is a quote).
/// Written apart from tipcast's own split_csv_line on purpose: the tests read the
/// recordings independently, so a bug in the writer cannot hide behind the same reader.
inline std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

/// A whole CSV file: header first. Fails the test if a row is not newline-terminated or
/// has a different number of fields from the header.
inline std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  const std::string text = read_file(path);
  std::vector<std::vector<std::string>> rows;
  EXPECT_TRUE(!text.empty() && text.back() == '\n') << path << " does not end with a newline";
  for (const auto& line : lines_of(text)) {
    rows.push_back(csv_fields(line));
    if (rows.size() > 1) {
      EXPECT_EQ(rows.back().size(), rows.front().size()) << path << " row " << rows.size() << ": " << line;
    }
  }
  return rows;
}

inline nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_file(path)); }

/// `tipcast run FILE --fast --no-server --quiet EXTRA...`
inline CommandResult run_fast(const fs::path& file, std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"run", file.string(), "--fast", "--no-server", "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  return run_tipcast(args);
}

/// Describes a finished command for assertion messages.
inline std::string describe(const CommandResult& r) {
  return "exit " + std::to_string(r.exit_code) + "\n--- stdout\n" + r.out + "--- stderr\n" + r.err;
}

/// A stand-in for the rig-fed pipelines: a noisy 2 Hz "deflection", a gain standing in
/// for fusion, a retiming delay standing in for a predictor, and two eval nodes.
inline const char* kScoredPipeline = R"(name: scored
clock: realtime
duration: 2
seed: ${seed}
args:
  seed: 1
  amp: 0.01
  horizon: 0.05
nodes:
  rig:
    kind: basic.signal
    params: {shape: sine, amplitude: "${amp}", frequency: 2.0, rate: 1000}
  noise:
    kind: basic.signal
    params: {shape: noise, amplitude: 0.001, rate: 1000}
  fusion:
    kind: basic.gain
    params: {gain: 1.0}
    inputs: {in: rig/out}
  predictor:
    kind: basic.delay
    params: {delay: "${horizon}", retime: true}
    inputs: {in: fusion/out}
  eval:
    kind: eval.score
    inputs: {value: predictor/out, reference: rig/out}
  eval_noise:
    kind: eval.score
    inputs: {value: noise/out, reference: rig/out}
)";

}  // namespace cli_test
