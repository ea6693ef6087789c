// tipcast/pipeline.hpp: pipeline files (docs/pipeline-file.md), ${ARG} substitution, --set.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "test_support.hpp"
#include "tipcast/pipeline.hpp"

using namespace tipcast;
using ::testing::HasSubstr;

namespace {

struct LineCol {
  int line = 0, column = 0;
  bool operator==(const LineCol&) const = default;
};

std::ostream& operator<<(std::ostream& os, const LineCol& p) { return os << p.line << ":" << p.column; }

/// 1-based line and column of the first occurrence of `needle` in `text`.
LineCol where(const std::string& text, const std::string& needle, std::size_t nth = 0) {
  std::size_t at = text.find(needle);
  for (std::size_t i = 0; i < nth && at != std::string::npos; ++i) at = text.find(needle, at + 1);
  if (at == std::string::npos) throw std::runtime_error("needle not found: " + needle);
  LineCol p{1, 1};
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

LineCol lc(const SourcePos& pos) { return {pos.line, pos.column}; }

PipelineConfig parse(const std::string& text, Diagnostics& diags, const std::vector<Override>& overrides = {}) {
  return parse_pipeline(text, "dir/demo.yaml", overrides, diags);
}

const NodeConfig& node(const PipelineConfig& c, const std::string& name) {
  for (const auto& n : c.nodes) {
    if (n.name == name) return n;
  }
  throw std::runtime_error("no node " + name);
}

const ParamEntry& param(const NodeConfig& n, const std::string& name) {
  for (const auto& p : n.params) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("no param " + name);
}

/// The one diagnostic whose message contains `text`.
const Diagnostic& diag(const Diagnostics& d, const std::string& text) {
  const Diagnostic* found = nullptr;
  for (const auto& item : d.items()) {
    if (item.message.find(text) != std::string::npos) {
      if (found) throw std::runtime_error("two diagnostics contain: " + text);
      found = &item;
    }
  }
  if (!found) throw std::runtime_error("no diagnostic contains: " + text + "\n" + d.str());
  return *found;
}

const std::string kDemo =
    "name: demo\n"
    "clock: realtime\n"
    "duration: 2.5\n"
    "seed: 7\n"
    "plugin_path: [extra, /abs/plugins]\n"
    "args:\n"
    "  port: 8765\n"
    "  amp: 1.5\n"
    "  shape: sine\n"
    "  tag: x\n"
    "  list: [1, 2, 3]\n"
    "record: {topics: [gen/out]}\n"
    "server: {listen: \"127.0.0.1:${port}\"}\n"
    "nodes:\n"
    "  gen:\n"
    "    kind: basic.signal\n"
    "    params: {shape: \"${shape}\", amplitude: \"${amp}\", offset: 0.5}\n"
    "  gain:\n"
    "    kind: basic.gain\n"
    "    params: {gain: 2, label: \"pre-${tag}-post\", values: \"${list}\"}\n"
    "    inputs: {in: gen/out}\n"
    "    on_error: skip\n"
    "  slow:\n"
    "    kind: basic.gain\n"
    "    inputs:\n"
    "      in: {from: gain/out, queue: {size: 4, policy: drop_oldest}}\n";

}  // namespace

TEST(CorePipeline, ParsesEverySection) {
  const std::string text = kDemo;
  Diagnostics d;
  const PipelineConfig c = parse(text, d);
  ASSERT_TRUE(d.empty()) << d.str();
  EXPECT_EQ(c.file, "dir/demo.yaml");
  EXPECT_EQ(c.dir, "dir");
  EXPECT_EQ(c.name, "demo");
  EXPECT_EQ(c.clock, ClockMode::realtime);
  EXPECT_EQ(c.duration_s, 2.5);
  EXPECT_EQ(c.seed, 7u);
  EXPECT_EQ(c.plugin_paths, (std::vector<std::string>{"dir/extra", "/abs/plugins"}));
  EXPECT_EQ(c.record_topics, (std::vector<std::string>{"gen/out"}));
  EXPECT_EQ(c.server["listen"].Scalar(), "127.0.0.1:8765");
  EXPECT_EQ(c.args["amp"].Scalar(), "1.5");

  ASSERT_EQ(c.nodes.size(), 3u);
  EXPECT_EQ(c.nodes[0].name, "gen");  // file order
  EXPECT_EQ(c.nodes[1].name, "gain");
  EXPECT_EQ(c.nodes[2].name, "slow");
  const NodeConfig& gen = node(c, "gen");
  EXPECT_EQ(gen.kind, "basic.signal");
  EXPECT_EQ(lc(gen.pos), where(text, "gen:"));
  EXPECT_EQ(lc(gen.kind_pos), where(text, "basic.signal"));
  EXPECT_EQ(gen.on_error, ErrorPolicy::stop);
  EXPECT_EQ(lc(param(gen, "offset").pos), where(text, "0.5}"));
  EXPECT_FALSE(param(gen, "offset").from_override);

  const NodeConfig& gain = node(c, "gain");
  EXPECT_EQ(gain.on_error, ErrorPolicy::skip);
  ASSERT_EQ(gain.inputs.size(), 1u);
  EXPECT_EQ(gain.inputs[0].port, "in");
  EXPECT_EQ(gain.inputs[0].topic, "gen/out");
  EXPECT_EQ(lc(gain.inputs[0].pos), where(text, "gen/out}"));
  EXPECT_FALSE(gain.inputs[0].queue_size.has_value());
  EXPECT_FALSE(gain.inputs[0].policy.has_value());

  const NodeConfig& slow = node(c, "slow");
  ASSERT_EQ(slow.inputs.size(), 1u);
  EXPECT_EQ(slow.inputs[0].topic, "gain/out");
  EXPECT_EQ(slow.inputs[0].queue_size, 4u);
  EXPECT_EQ(slow.inputs[0].policy, QueuePolicy::drop_oldest);
  EXPECT_EQ(lc(slow.inputs[0].pos), where(text, "gain/out,"));
}

TEST(CorePipeline, DefaultsWhenSectionsAreLeftOut) {
  Diagnostics d;
  const PipelineConfig c = parse("nodes:\n  g: {kind: basic.signal}\n", d);
  ASSERT_TRUE(d.empty()) << d.str();
  EXPECT_EQ(c.name, "demo");  // the file's stem
  EXPECT_EQ(c.clock, ClockMode::fast);
  EXPECT_EQ(c.duration_s, 10.0);
  EXPECT_EQ(c.seed, 1u);
  EXPECT_TRUE(c.record_topics.empty());
  EXPECT_TRUE(c.plugin_paths.empty());
}

TEST(CorePipeline, ArgumentsAreSubstituted) {
  Diagnostics d;
  const PipelineConfig c = parse(kDemo, d);
  ASSERT_TRUE(d.empty()) << d.str();
  const NodeConfig& gen = node(c, "gen");
  EXPECT_EQ(param(gen, "shape").value.Scalar(), "sine");
  EXPECT_EQ(param(gen, "amplitude").value.Scalar(), "1.5");
  EXPECT_EQ(param(gen, "amplitude").value.as<double>(), 1.5);
  const NodeConfig& gain = node(c, "gain");
  EXPECT_EQ(param(gain, "label").value.Scalar(), "pre-x-post");  // inside a string
  const YAML::Node list = param(gain, "values").value;        // a whole value keeps its YAML type
  ASSERT_TRUE(list.IsSequence());
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[2].as<int>(), 3);
}

TEST(CorePipeline, ArgumentsFeedTopLevelSettings) {
  Diagnostics d;
  const PipelineConfig c = parse(
      "args: {t: 4, s: 9, mode: realtime, title: run}\n"
      "name: \"${title}-1\"\n"
      "duration: ${t}\n"
      "seed: ${s}\n"
      "clock: ${mode}\n"
      "nodes: {g: {kind: basic.signal}}\n",
      d);
  ASSERT_TRUE(d.empty()) << d.str();
  EXPECT_EQ(c.name, "run-1");
  EXPECT_EQ(c.duration_s, 4.0);
  EXPECT_EQ(c.seed, 9u);
  EXPECT_EQ(c.clock, ClockMode::realtime);
}

TEST(CorePipeline, UndefinedArgumentIsAnErrorAtItsPosition) {
  const std::string text =
      "args: {amp: 1}\n"
      "nodes:\n"
      "  gen:\n"
      "    kind: basic.signal\n"
      "    params:\n"
      "      amplitude: ${amp}\n"
      "      offset: \"${nope}\"\n"
      "      phase: \"a ${missing} b\"\n"
      "duration: ${dur}\n";
  Diagnostics d;
  parse(text, d);
  const Diagnostic& nope = diag(d, "'${nope}'");
  EXPECT_EQ(nope.message, "undefined argument '${nope}' (define it under 'args:')");
  EXPECT_EQ(lc(nope.pos), where(text, "\"${nope}\""));
  EXPECT_EQ(nope.pos.file, "dir/demo.yaml");
  EXPECT_EQ(lc(diag(d, "'${missing}'").pos), where(text, "\"a ${missing}"));
  EXPECT_EQ(lc(diag(d, "'${dur}'").pos), where(text, "${dur}"));
  EXPECT_EQ(lc(diag(d, "duration must be").pos), where(text, "${dur}"));  // and the value it left
  EXPECT_EQ(d.items().size(), 4u) << d.str();
  EXPECT_EQ(diag(d, "'${nope}'").str(), "dir/demo.yaml:7:15: error: undefined argument '${nope}' (define it under 'args:')");
}

TEST(CorePipeline, MalformedSubstitutionsAreErrors) {
  Diagnostics d;
  parse(
      "args: {list: [1, 2]}\n"
      "nodes:\n"
      "  gen:\n"
      "    kind: basic.signal\n"
      "    params: {shape: \"${shape\", offset: \"x${list}\"}\n",
      d);
  EXPECT_EQ(diag(d, "unterminated").pos.line, 5);
  EXPECT_EQ(diag(d, "not a scalar").pos.line, 5);
}

TEST(CorePipeline, ParseOverride) {
  auto o = parse_override("gain.gain=2.5");
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->key, "gain.gain");
  EXPECT_EQ(o->value, "2.5");
  o = parse_override("args.name=a=b");
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->key, "args.name");
  EXPECT_EQ(o->value, "a=b");  // only the first '=' splits
  o = parse_override("x.y=");
  ASSERT_TRUE(o.has_value());
  EXPECT_EQ(o->value, "");
  EXPECT_FALSE(parse_override("gain.gain").has_value());
  EXPECT_FALSE(parse_override("=2").has_value());
  EXPECT_FALSE(parse_override("").has_value());
}

TEST(CorePipeline, SetOverridesNodeParameters) {
  const std::string text = kDemo;
  Diagnostics d;
  const PipelineConfig c = parse(text, d,
                                 {{"gain.gain", "5"},
                                  {"gain.offset", "0.25"},
                                  {"gen.shape", "${tag}"},
                                  {"slow.gain", "[1, 2]"},
                                  {"gen.phase", "not: valid: yaml"}});
  ASSERT_TRUE(d.empty()) << d.str();
  const NodeConfig& gain = node(c, "gain");
  const ParamEntry& g = param(gain, "gain");
  EXPECT_EQ(g.value.Scalar(), "5");
  EXPECT_TRUE(g.from_override);
  EXPECT_EQ(lc(g.pos), where(text, "2, label"));  // replaces the file's entry, keeps its place
  std::size_t gains = 0;
  for (const auto& p : gain.params) gains += p.name == "gain";
  EXPECT_EQ(gains, 1u);
  const ParamEntry& off = param(gain, "offset");  // not in the file: added, placed at the node
  EXPECT_TRUE(off.from_override);
  EXPECT_EQ(off.value.Scalar(), "0.25");
  EXPECT_EQ(lc(off.pos), where(text, "gain:"));
  EXPECT_EQ(param(node(c, "gen"), "shape").value.Scalar(), "x");  // ${ARG} works in --set too
  EXPECT_TRUE(param(node(c, "slow"), "gain").value.IsSequence());  // YAML value
  EXPECT_EQ(param(node(c, "gen"), "phase").value.Scalar(), "not: valid: yaml");  // not YAML: a string
}

TEST(CorePipeline, SetOverridesArguments) {
  Diagnostics d;
  const PipelineConfig c = parse(kDemo, d, {{"args.amp", "3"}, {"args.list", "[4]"}});
  ASSERT_TRUE(d.empty()) << d.str();
  EXPECT_EQ(param(node(c, "gen"), "amplitude").value.Scalar(), "3");
  EXPECT_EQ(param(node(c, "gain"), "values").value.size(), 1u);
  EXPECT_EQ(c.args["amp"].Scalar(), "3");
  EXPECT_FALSE(param(node(c, "gen"), "amplitude").from_override);  // the file's entry, new argument
}

TEST(CorePipeline, BadOverridesAreReported) {
  Diagnostics d;
  parse(kDemo, d,
        {{"args.nope", "1"}, {"ghost.gain", "1"}, {"nodot", "1"}, {"gain.", "1"}, {".gain", "1"}});
  EXPECT_EQ(d.items().size(), 5u) << d.str();
  EXPECT_EQ(diag(d, "args.nope").message, "--set args.nope: the pipeline has no argument 'nope'");
  EXPECT_EQ(diag(d, "ghost.gain").message, "--set ghost.gain: the pipeline has no node 'ghost'");
  EXPECT_THAT(diag(d, "--set nodot").message, HasSubstr("expected NODE.PARAM or args.NAME"));
  EXPECT_THAT(diag(d, "--set gain.:").message, HasSubstr("expected NODE.PARAM or args.NAME"));
  EXPECT_THAT(diag(d, "--set .gain").message, HasSubstr("expected NODE.PARAM or args.NAME"));
}

// A misspelt node or argument in --set gets "did you mean", as every other typo does.
TEST(CorePipeline, MisspeltOverrideSuggestsTheClosestName) {
  Diagnostics d;
  parse(kDemo, d, {{"gainn.gain", "1"}, {"args.ampp", "2"}, {"sloww.gain", "3"}});
  EXPECT_EQ(d.items().size(), 3u) << d.str();
  EXPECT_EQ(diag(d, "gainn.gain").message, "--set gainn.gain: the pipeline has no node 'gainn'; did you mean 'gain'?");
  EXPECT_EQ(diag(d, "args.ampp").message, "--set args.ampp: the pipeline has no argument 'ampp'; did you mean 'amp'?");
  EXPECT_EQ(diag(d, "sloww.gain").message, "--set sloww.gain: the pipeline has no node 'sloww'; did you mean 'slow'?");
  EXPECT_EQ(lc(diag(d, "args.ampp").pos), where(kDemo, "port:"));  // at the args block
}

TEST(CorePipeline, LoadsFromFileAndResolvesPathsAgainstIt) {
  tipcast_test::TempDir tmp;
  const auto file = tmp / "sub" / "my_pipe.yaml";
  tipcast_test::write_file(file,
                           "args: {amp: 2}\n"
                           "plugin_path: plugins\n"
                           "nodes:\n"
                           "  gen: {kind: basic.signal, params: {amplitude: \"${amp}\"}}\n");
  Diagnostics d;
  const PipelineConfig c = load_pipeline(file.string(), {{"args.amp", "4"}}, d);
  ASSERT_TRUE(d.empty()) << d.str();
  EXPECT_EQ(c.file, file.string());
  EXPECT_EQ(std::filesystem::path(c.dir), file.parent_path());
  EXPECT_EQ(c.name, "my_pipe");
  EXPECT_EQ(std::filesystem::path(c.plugin_paths.at(0)), file.parent_path() / "plugins");
  EXPECT_EQ(param(node(c, "gen"), "amplitude").value.Scalar(), "4");
}

TEST(CorePipeline, MissingFileIsReported) {
  tipcast_test::TempDir tmp;
  Diagnostics d;
  load_pipeline((tmp / "absent.yaml").string(), {}, d);
  ASSERT_EQ(d.items().size(), 1u);
  EXPECT_THAT(d.items()[0].message, HasSubstr("cannot open pipeline file"));
  EXPECT_EQ(d.items()[0].pos.file, (tmp / "absent.yaml").string());
}

TEST(CorePipeline, YamlSyntaxErrorHasPosition) {
  Diagnostics d;
  parse("nodes:\n  gen: {kind: basic.signal\n  other: 1\n", d);
  ASSERT_EQ(d.items().size(), 1u);
  EXPECT_THAT(d.items()[0].message, HasSubstr("YAML syntax"));
  EXPECT_GE(d.items()[0].pos.line, 2);
  EXPECT_GE(d.items()[0].pos.column, 1);
}

TEST(CorePipeline, NotAMapOrNoNodes) {
  {
    Diagnostics d;
    parse("", d);
    ASSERT_EQ(d.items().size(), 1u);
    EXPECT_EQ(d.items()[0].message, "a pipeline file must be a YAML map");
    EXPECT_EQ(lc(d.items()[0].pos), (LineCol{1, 1}));
  }
  {
    Diagnostics d;
    parse("- a\n- b\n", d);
    EXPECT_EQ(diag(d, "must be a YAML map").pos.line, 1);
  }
  {
    Diagnostics d;
    parse("name: x\n", d);
    EXPECT_EQ(diag(d, "has no 'nodes'").pos.line, 1);
  }
  {
    Diagnostics d;
    parse("nodes: [a, b]\n", d);
    EXPECT_THAT(diag(d, "'nodes' must be a map").message, HasSubstr("NAME: {kind, params, inputs}"));
  }
}

TEST(CorePipeline, EveryProblemIsReportedWithItsPosition) {
  const std::string text =
      "clock: sometimes\n"
      "duration: -1\n"
      "seed: -3\n"
      "colour: blue\n"
      "nodes:\n"
      "  gen:\n"
      "    kind: basic.signal\n"
      "    colour: red\n"
      "    on_error: ignore\n"
      "  bad name:\n"
      "    kind: basic.gain\n"
      "  nokind:\n"
      "    params: {a: 1}\n"
      "  gain:\n"
      "    kind: basic.gain\n"
      "    params: {gain: 1, gain: 2}\n"
      "    inputs:\n"
      "      in: {from: gen/out, queue: {size: 0, policy: newest, colour: 1}}\n"
      "      x: genout\n"
      "      y: {queue: {size: 1}}\n"
      "      z: [a, b]\n";
  Diagnostics d;
  parse(text, d);
  EXPECT_EQ(lc(diag(d, "clock must be").pos), where(text, "sometimes"));
  EXPECT_EQ(lc(diag(d, "duration must be").pos), where(text, "-1"));
  EXPECT_EQ(lc(diag(d, "seed must be").pos), where(text, "-3"));
  EXPECT_EQ(lc(diag(d, "unknown top-level key 'colour'").pos), where(text, "colour: blue"));
  EXPECT_EQ(lc(diag(d, "unknown key 'colour' in node 'gen'").pos), where(text, "colour: red"));
  EXPECT_EQ(lc(diag(d, "on_error must be").pos), where(text, "ignore"));
  EXPECT_EQ(lc(diag(d, "node name 'bad name'").pos), where(text, "bad name"));
  EXPECT_EQ(lc(diag(d, "node 'nokind' has no 'kind'").pos), where(text, "nokind"));
  EXPECT_EQ(lc(diag(d, "parameter 'gain' of node 'gain' is given twice").pos), where(text, "gain: 2"));
  EXPECT_EQ(lc(diag(d, "queue size must be").pos), where(text, "0, policy"));
  EXPECT_EQ(lc(diag(d, "queue policy must be").pos), where(text, "newest"));
  EXPECT_EQ(lc(diag(d, "unknown key 'colour' in queue").pos), where(text, "colour: 1"));
  EXPECT_EQ(lc(diag(d, "'genout' must be written NODE/OUTPUT").pos), where(text, "genout"));
  EXPECT_EQ(lc(diag(d, "input 'y' of node 'gain' needs 'from").pos), where(text, "{queue: {size: 1}}"));
  EXPECT_EQ(lc(diag(d, "input 'z' of node 'gain' must be NODE/OUTPUT").pos), where(text, "[a, b]"));
  EXPECT_EQ(d.items().size(), 15u) << d.str();
  for (const auto& item : d.items()) {
    EXPECT_GT(item.pos.line, 0) << item.message;
    EXPECT_GT(item.pos.column, 0) << item.message;
  }
}

TEST(CorePipeline, DiagnosticText) {
  Diagnostics d;
  d.error({"a.yaml", 3, 7}, "first");
  d.error({"a.yaml", 10, 1}, "second");
  EXPECT_EQ(d.items()[0].str(), "a.yaml:3:7: error: first");
  EXPECT_EQ(d.str(), "a.yaml:3:7: error: first\na.yaml:10:1: error: second\n");
  const ConfigurationFailed e(d);
  EXPECT_EQ(std::string(e.what()), d.str());
  EXPECT_EQ(e.diagnostics().items().size(), 2u);
}

TEST(CorePipeline, YamlToParamValue) {
  auto spec = [](ParamType t) {
    ParamSpec s;
    s.name = std::string("p");
    s.type = t;
    return s;
  };
  ParamValue v;
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::boolean), YAML::Load("true"), v));
  EXPECT_EQ(v, ParamValue{true});
  EXPECT_THAT(*yaml_to_param_value(spec(ParamType::boolean), YAML::Load("maybe"), v), HasSubstr("expects bool"));
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::integer), YAML::Load("-12"), v));
  EXPECT_EQ(v, ParamValue{std::int64_t{-12}});
  EXPECT_THAT(*yaml_to_param_value(spec(ParamType::integer), YAML::Load("1.5"), v), HasSubstr("expects int, got '1.5'"));
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::number), YAML::Load("2"), v));
  EXPECT_EQ(v, ParamValue{2.0});
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::number), YAML::Load("1e-3"), v));
  EXPECT_EQ(v, ParamValue{1e-3});
  EXPECT_THAT(*yaml_to_param_value(spec(ParamType::number), YAML::Load("abc"), v), HasSubstr("expects double"));
  EXPECT_THAT(*yaml_to_param_value(spec(ParamType::number), YAML::Load("[1]"), v), HasSubstr("expects double"));
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::string), YAML::Load("hello"), v));
  EXPECT_EQ(v, ParamValue{std::string("hello")});
  EXPECT_THAT(*yaml_to_param_value(spec(ParamType::string), YAML::Load("{a: 1}"), v), HasSubstr("got a map"));
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::number_list), YAML::Load("[1, 2.5]"), v));
  EXPECT_EQ(v, (ParamValue{std::vector<double>{1, 2.5}}));
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::number_list), YAML::Load("3"), v));
  EXPECT_EQ(v, ParamValue{std::vector<double>{3}});
  EXPECT_TRUE(yaml_to_param_value(spec(ParamType::number_list), YAML::Load("[1, x]"), v));
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::string_list), YAML::Load("[a, b]"), v));
  EXPECT_EQ(v, (ParamValue{std::vector<std::string>{"a", "b"}}));
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::string_list), YAML::Load("a"), v));
  EXPECT_EQ(v, ParamValue{std::vector<std::string>{"a"}});
  EXPECT_TRUE(yaml_to_param_value(spec(ParamType::string_list), YAML::Load("[[a]]"), v));
  EXPECT_FALSE(yaml_to_param_value(spec(ParamType::yaml), YAML::Load("{a: 1, b: [2, 3]}"), v));
  const YAML::Node back = YAML::Load(std::get<std::string>(v));  // structured text that reads back
  EXPECT_EQ(back["b"][1].as<int>(), 3);
  EXPECT_EQ(*yaml_to_param_value(spec(ParamType::number), YAML::Node(), v), "has no value");
  EXPECT_EQ(*yaml_to_param_value(spec(ParamType::number), YAML::Load("~"), v), "has no value");
}
