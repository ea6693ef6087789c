// The fuzz targets in the normal test suite (GCC, Release, `make test`): every seed of
// tests/fuzz/corpus/<target>/ and every input a fuzzer once broke tipcast with, kept in
// tests/fuzz/regressions/<target>/, goes through the same entry function the fuzzer calls.
// A broken property aborts the test binary, which ctest reports as a failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include "fuzz_target.hpp"

namespace {

namespace fs = std::filesystem;

struct Target {
  const char* name;
  int (*entry)(const std::uint8_t*, std::size_t);
};

// How gtest (and so ctest's test list) shows a target: its name, not the struct's bytes,
// which held two pointers and so changed from build to build.
void PrintTo(const Target& t, std::ostream* os) { *os << t.name; }

const Target kTargets[] = {
#include "fuzz_target_table.inc"
};

std::vector<fs::path> inputs(const std::string& kind, const std::string& target) {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(TIPCAST_FUZZ_DIR) / kind / target;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().filename().string().front() != '.') out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

void run_all(const Target& t, const std::string& kind, std::size_t at_least) {
  const auto files = inputs(kind, t.name);
  EXPECT_GE(files.size(), at_least) << kind << "/" << t.name;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(t.entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0);
  }
}

class FuzzInputs : public ::testing::TestWithParam<Target> {};

TEST_P(FuzzInputs, SeedCorpusPasses) { run_all(GetParam(), "corpus", 3); }

TEST_P(FuzzInputs, RegressionsPass) { run_all(GetParam(), "regressions", 0); }

TEST_P(FuzzInputs, EmptyAndTinyInputsPass) {
  const std::uint8_t bytes[] = {0, 1, 2, 0xff};
  for (std::size_t n = 0; n <= sizeof bytes; ++n) EXPECT_EQ(GetParam().entry(bytes, n), 0);
}

INSTANTIATE_TEST_SUITE_P(Fuzz, FuzzInputs, ::testing::ValuesIn(kTargets),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
