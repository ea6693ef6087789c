// The corpus of broken pipeline files in broken/: each NAME.yaml comes with NAME.expected,
// the exact error lines tipcast must print (with @FILE@ for the path given on the command
// line and @DIR@ for its directory), and optionally NAME.args, extra arguments one per
// line (--set cases). `validate` and `run` (and `graph`, for a few) must exit 2, print
// exactly those lines on stderr and start nothing: no recording directory, no summary.
#include <algorithm>

#include "cli_util.hpp"

namespace cli_test {
namespace {

fs::path corpus_dir() { return source_dir() / "tests" / "cli" / "broken"; }

std::vector<std::string> corpus_names() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(corpus_dir())) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (auto pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos + to.size())) {
    text.replace(pos, from.size(), to);
  }
  return text;
}

struct Case {
  fs::path file;
  std::vector<std::string> extra_args;
  std::vector<std::string> expected;
};

Case load_case(const std::string& name) {
  Case c;
  c.file = corpus_dir() / (name + ".yaml");
  const fs::path args = corpus_dir() / (name + ".args");
  if (fs::exists(args)) c.extra_args = lines_of(read_file(args));
  const fs::path expected = corpus_dir() / (name + ".expected");
  if (!fs::exists(expected)) {
    ADD_FAILURE() << expected << " is missing";
    return c;
  }
  for (const auto& line : lines_of(read_file(expected))) {
    c.expected.push_back(replace_all(replace_all(line, "@FILE@", c.file.string()), "@DIR@", corpus_dir().string()));
  }
  return c;
}

class CliBroken : public ::testing::TestWithParam<std::string> {};

TEST_P(CliBroken, ValidateReportsExactlyTheExpectedErrors) {
  const Case c = load_case(GetParam());
  std::vector<std::string> args = {"validate", c.file.string()};
  args.insert(args.end(), c.extra_args.begin(), c.extra_args.end());
  const auto r = run_tipcast(args);
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_EQ(lines_of(r.err), c.expected) << describe(r);
  EXPECT_EQ(r.out, "");
}

TEST_P(CliBroken, RunReportsTheSameErrorsAndStartsNothing) {
  const Case c = load_case(GetParam());
  TempDir tmp;
  std::vector<std::string> extra = {"--record", (tmp / "rec").string(), "--summary-json", (tmp / "summary.json").string()};
  extra.insert(extra.end(), c.extra_args.begin(), c.extra_args.end());
  const auto r = run_fast(c.file, extra);
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_EQ(lines_of(r.err), c.expected) << describe(r);
  EXPECT_FALSE(fs::exists(tmp / "rec")) << "a recording was started";
  EXPECT_FALSE(fs::exists(tmp / "summary.json")) << "a summary was written";
}

INSTANTIATE_TEST_SUITE_P(Corpus, CliBroken, ::testing::ValuesIn(corpus_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

TEST(CliBrokenCorpus, IsLargeAndComplete) {
  const auto names = corpus_names();
  EXPECT_GE(names.size(), 25u);
  for (const auto& name : names) {
    EXPECT_TRUE(fs::exists(corpus_dir() / (name + ".expected"))) << name;
  }
  // No stray expectation without its pipeline.
  for (const auto& entry : fs::directory_iterator(corpus_dir())) {
    const auto ext = entry.path().extension();
    if (ext == ".expected" || ext == ".args") {
      EXPECT_TRUE(fs::exists(corpus_dir() / (entry.path().stem().string() + ".yaml"))) << entry.path();
    }
  }
}

// `graph` loads a pipeline as `validate` does: a few of the corpus, to keep the suite quick.
TEST(CliBrokenCorpus, GraphRefusesBrokenPipelines) {
  for (const std::string name : {"unknown_kind", "cycle", "several_errors", "set_unknown_param"}) {
    const Case c = load_case(name);
    for (const bool dot : {false, true}) {
      std::vector<std::string> args = {"graph", c.file.string()};
      if (dot) args.push_back("--dot");
      args.insert(args.end(), c.extra_args.begin(), c.extra_args.end());
      const auto r = run_tipcast(args);
      EXPECT_EQ(r.exit_code, 2) << name << " " << describe(r);
      EXPECT_EQ(lines_of(r.err), c.expected) << name;
      EXPECT_EQ(r.out, "") << name;
    }
  }
}

// Every expected line of a configuration error has the form of docs/pipeline-file.md#configuration-errors.
TEST(CliBrokenCorpus, ErrorsHaveFileLineColumn) {
  for (const auto& name : corpus_names()) {
    const Case c = load_case(name);
    for (const auto& line : c.expected) {
      if (line.rfind("tipcast: error: --set ", 0) == 0) continue;  // a malformed argument, not the file
      const std::string prefix = c.file.string() + ":";
      ASSERT_EQ(line.rfind(prefix, 0), 0u) << name << ": " << line;
      const std::string rest = line.substr(prefix.size());
      int l = 0, col = 0;
      char tail[16] = {};
      ASSERT_EQ(std::sscanf(rest.c_str(), "%d:%d: %15[a-z]", &l, &col, tail), 3) << name << ": " << line;
      EXPECT_GT(l, 0) << name << ": " << line;
      EXPECT_GT(col, 0) << name << ": " << line;
      EXPECT_STREQ(tail, "error") << name << ": " << line;
    }
  }
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// pipelines/replay_compare.yaml without a recording: the cause, once, not buried under
// twelve "refers to unknown node 'rig'" for the inputs that take the replay's topics.
TEST(CliBrokenCorpus, ReplayCompareWithoutItsRecordingReportsOnlyTheCause) {
  const fs::path file = source_dir() / "pipelines" / "replay_compare.yaml";
  // The replay node's line in the file (the error points at it, whatever comments precede it).
  std::string at;
  {
    const std::vector<std::string> text = lines_of(read_file(file));
    for (std::size_t i = 0; i < text.size() && at.empty(); ++i)
      if (text[i] == "  replay:") at = ":" + std::to_string(i + 1) + ":3: ";
    ASSERT_FALSE(at.empty()) << "no '  replay:' line in " << file;
  }
  auto r = run_tipcast({"validate", file.string()});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_EQ(lines_of(r.err),
            std::vector<std::string>{file.string() + at + "error: node 'replay' (replay.recording) needs parameter 'dir'"})
      << describe(r);
  TempDir tmp;
  const std::string missing = (tmp / "no_recording").string();
  r = run_tipcast({"validate", file.string(), "--set", "replay.dir=" + missing});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_EQ(lines_of(r.err), std::vector<std::string>{file.string() + at + "error: node 'replay': " + missing +
                                                      "/meta.yaml: no recording here (meta.yaml not found)"})
      << describe(r);
}

}  // namespace
}  // namespace cli_test
