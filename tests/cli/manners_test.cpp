// Command-line manners (docs/cli.md): help, exit statuses of bad usage, clear
// messages, the plugin listing (human and JSON) and the graph views.
#include <set>

#include "cli_util.hpp"

namespace cli_test {
namespace {

fs::path default_pipeline() { return source_dir() / "pipelines" / "default.yaml"; }

TEST(CliManners, HelpOnEverySubcommandExitsZero) {
  for (const std::string sub : {"run", "validate", "plugins", "graph", "sweep"}) {
    const auto r = run_tipcast({sub, "--help"});
    EXPECT_EQ(r.exit_code, 0) << sub << "\n" << describe(r);
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << sub << "\n" << describe(r);
    EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
  }
  const auto top = run_tipcast({"--help"});
  EXPECT_EQ(top.exit_code, 0) << describe(top);
  for (const std::string sub : {"run", "validate", "plugins", "graph", "sweep"}) {
    EXPECT_NE(top.out.find(sub), std::string::npos) << "top-level help does not list " << sub;
  }
}

TEST(CliManners, RunHelpListsTheContractOptions) {
  const auto r = run_tipcast({"run", "--help"});
  for (const std::string opt : {"--set", "--duration", "--fast", "--realtime", "--record", "--summary-json", "--listen",
                                "--no-server", "--token", "--quiet"}) {
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
  }
  const auto s = run_tipcast({"sweep", "--help"});
  for (const std::string opt : {"--grid", "--jobs", "--out", "--fast"}) EXPECT_NE(s.out.find(opt), std::string::npos) << opt;
}

TEST(CliManners, UnknownSubcommandIsBadUsage) {
  const auto r = run_tipcast({"frobnicate"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err.rfind("tipcast: error: unknown command 'frobnicate' (commands: run, validate, plugins, graph, sweep", 0), 0u)
      << describe(r);
  EXPECT_EQ(r.out, "");
}

TEST(CliManners, NoSubcommandIsBadUsage) {
  const auto r = run_tipcast({});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_NE(r.err.find("subcommand is required"), std::string::npos) << describe(r);
  const auto opt = run_tipcast({"--bogus"});
  EXPECT_EQ(opt.exit_code, 2) << describe(opt);
  EXPECT_FALSE(opt.err.empty());
}

TEST(CliManners, UnknownOptionIsBadUsage) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"run", default_pipeline().string(), "--bogus"},
        std::vector<std::string>{"validate", default_pipeline().string(), "--fast"},
        std::vector<std::string>{"plugins", "--dot"},
        std::vector<std::string>{"graph", default_pipeline().string(), "--json"}}) {
    const auto r = run_tipcast(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << describe(r);
    EXPECT_NE(r.err.find("tipcast " + args[0] + ": error: unknown option '" + args.back() + "'"), std::string::npos)
        << describe(r);
  }
  // A stray positional argument is CLI11's to explain.
  const auto stray = run_tipcast({"validate", default_pipeline().string(), "extra"});
  EXPECT_EQ(stray.exit_code, 2) << describe(stray);
  EXPECT_NE(stray.err.find("not expected"), std::string::npos) << describe(stray);
}

TEST(CliManners, AMisspeltOptionGetsADidYouMean) {
  const auto r = run_tipcast({"run", default_pipeline().string(), "--fsat", "--no-server"});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_EQ(r.err, "tipcast run: error: unknown option '--fsat'; did you mean '--fast'?\n"
                   "Run with --help for more information.\n");
  const auto value = run_tipcast({"run", default_pipeline().string(), "--summary-jsno=x.json"});
  EXPECT_NE(value.err.find("unknown option '--summary-jsno'; did you mean '--summary-json'?"), std::string::npos)
      << describe(value);
  const auto sweep = run_tipcast({"sweep", default_pipeline().string(), "--grid", "args.seed=1", "--out", "x", "--jbos", "2"});
  EXPECT_NE(sweep.err.find("unknown option '--jbos'; did you mean '--jobs'?"), std::string::npos) << describe(sweep);
  const auto far = run_tipcast({"plugins", "--frobnicate"});
  EXPECT_EQ(far.err.find("did you mean"), std::string::npos) << describe(far);
}

TEST(CliManners, PluginsShowsOneKindWhenNamed) {
  const auto one = run_tipcast({"plugins", "basic.gain"});
  ASSERT_EQ(one.exit_code, 0) << describe(one);
  EXPECT_EQ(one.out.rfind("basic.gain\n", 0), 0u) << one.out;
  EXPECT_NE(one.out.find("param gain"), std::string::npos) << one.out;
  EXPECT_EQ(one.out.find("basic.delay"), std::string::npos) << "other kinds listed:\n" << one.out;
  const auto json = run_tipcast({"plugins", "fusion.ekf", "--json"});
  ASSERT_EQ(json.exit_code, 0) << describe(json);
  const auto j = nlohmann::json::parse(json.out);
  ASSERT_EQ(j["kinds"].size(), 1u);
  EXPECT_EQ(j["kinds"][0]["kind"], "fusion.ekf");
  const auto typo = run_tipcast({"plugins", "basic.gian"});
  EXPECT_EQ(typo.exit_code, 2) << describe(typo);
  EXPECT_NE(typo.err.find("no node kind 'basic.gian'; did you mean 'basic.gain'?"), std::string::npos) << describe(typo);
  EXPECT_EQ(typo.out, "");
}

TEST(CliManners, MissingArgumentsAreBadUsage) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"run"}, std::vector<std::string>{"validate"}, std::vector<std::string>{"graph"},
        std::vector<std::string>{"sweep", default_pipeline().string(), "--out", "x"},
        std::vector<std::string>{"sweep", default_pipeline().string(), "--grid", "args.seed=1,2"},
        std::vector<std::string>{"run", default_pipeline().string(), "--set"}}) {
    const auto r = run_tipcast(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << " " << describe(r);
    EXPECT_FALSE(r.err.empty());
  }
}

TEST(CliManners, BadOptionValuesAreBadUsageWithAClearMessage) {
  for (const std::string d : {"-1", "0", "soon", "inf"}) {
    const auto r = run_tipcast({"run", default_pipeline().string(), "--fast", "--no-server", "--duration", d});
    EXPECT_EQ(r.exit_code, 2) << d << " " << describe(r);
    EXPECT_NE(r.err.find("must be a number of seconds above 0, got '" + d + "'"), std::string::npos) << describe(r);
    EXPECT_LT(r.err.size(), 300u) << "an unreadable message: " << r.err;
  }
  const auto both = run_tipcast({"run", default_pipeline().string(), "--fast", "--realtime"});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("--fast excludes --realtime"), std::string::npos) << describe(both);
  TempDir tmp;
  const auto jobs = run_tipcast({"sweep", default_pipeline().string(), "--grid", "args.seed=1,2", "--jobs", "0", "--out",
                                 (tmp / "out").string()});
  EXPECT_EQ(jobs.exit_code, 2) << describe(jobs);
  EXPECT_FALSE(fs::exists(tmp / "out"));
  const auto grid = run_tipcast({"sweep", default_pipeline().string(), "--grid", "args.seed", "--out", (tmp / "out").string()});
  EXPECT_EQ(grid.exit_code, 2) << describe(grid);
  EXPECT_NE(grid.err.find("--grid 'args.seed': expected KEY=V1,V2,..."), std::string::npos) << describe(grid);
  const auto empty = run_tipcast({"sweep", default_pipeline().string(), "--grid", "args.seed=1,,2", "--out", (tmp / "out").string()});
  EXPECT_EQ(empty.exit_code, 2) << describe(empty);
  EXPECT_NE(empty.err.find("empty value"), std::string::npos) << describe(empty);
  EXPECT_FALSE(fs::exists(tmp / "out"));
}

TEST(CliManners, MissingPipelineFileIsAClearConfigurationError) {
  TempDir tmp;
  const std::string missing = (tmp / "no_such.yaml").string();
  for (const std::string sub : {"validate", "run", "graph"}) {
    const auto r = sub == "run" ? run_fast(missing) : run_tipcast({sub, missing});
    EXPECT_EQ(r.exit_code, 2) << sub << " " << describe(r);
    EXPECT_EQ(r.err, missing + ":0:0: error: cannot open pipeline file: No such file or directory\n") << sub;
  }
  const auto sweep = run_tipcast({"sweep", missing, "--grid", "args.seed=1,2", "--out", (tmp / "out").string()});
  EXPECT_EQ(sweep.exit_code, 2) << describe(sweep);
  EXPECT_NE(sweep.err.find("cannot open pipeline file"), std::string::npos) << describe(sweep);
  EXPECT_FALSE(fs::exists(tmp / "out"));
  const auto dir = run_tipcast({"validate", tmp.path().string()});
  EXPECT_EQ(dir.exit_code, 2);
  EXPECT_EQ(dir.err, tmp.path().string() + ":0:0: error: cannot read pipeline file: it is a directory\n");
}

/// A small pipeline with a known graph.
constexpr const char* kSmall = R"(name: small
clock: realtime
duration: 3
seed: ${seed}
args: {seed: 4}
nodes:
  rig: {kind: basic.signal, params: {rate: 100}}
  fusion: {kind: basic.gain, inputs: {in: rig/out}}
  predictor: {kind: basic.delay, params: {retime: true}, inputs: {in: fusion/out}}
  eval: {kind: eval.score, inputs: {value: predictor/out, reference: rig/out}}
  probe: {kind: basic.probe, inputs: {in: {from: eval/error, queue: {size: 4, policy: drop_oldest}}}}
)";

struct Small {
  TempDir tmp;
  fs::path file = tmp / "small.yaml";
  Small() { write_file(file, kSmall); }
};

TEST(CliManners, ValidateSaysOkWithCounts) {
  Small s;
  const auto r = run_tipcast({"validate", s.file.string()});
  EXPECT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_EQ(r.out, s.file.string() + ": ok (5 nodes, 6 topics)\n");  // 5 outputs + runtime/events
  EXPECT_EQ(r.err, "");
  const auto set = run_tipcast({"validate", s.file.string(), "--set", "fusion.gain=2", "--set", "args.seed=3"});
  EXPECT_EQ(set.exit_code, 0) << describe(set);
  // The shipped pipelines validate too.
  const auto def = run_tipcast({"validate", default_pipeline().string()});
  EXPECT_EQ(def.exit_code, 0) << describe(def);
  EXPECT_EQ(def.err, "");
}

// --- plugins --------------------------------------------------------------------------

const std::set<std::string> kKinds = {"basic.signal", "basic.gain", "basic.delay", "basic.decimator",
                                      "basic.probe",  "eval.score", "replay.recording"};

TEST(CliPlugins, JsonHasTheContractShape) {
  const auto r = run_tipcast({"plugins", "--json"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_object());
  ASSERT_TRUE(j.contains("kinds"));
  ASSERT_TRUE(j["kinds"].is_array());
  std::set<std::string> seen;
  for (const auto& k : j["kinds"]) {
    ASSERT_TRUE(k["kind"].is_string());
    const std::string kind = k["kind"];
    SCOPED_TRACE(kind);
    seen.insert(kind);
    EXPECT_TRUE(k["plugin"].is_string());
    EXPECT_FALSE(k["plugin"].get<std::string>().empty());
    EXPECT_TRUE(k["description"].is_string());
    EXPECT_FALSE(k["description"].get<std::string>().empty());
    for (const char* ports : {"inputs", "outputs"}) {
      ASSERT_TRUE(k[ports].is_array()) << ports;
      for (const auto& p : k[ports]) {
        EXPECT_TRUE(p["name"].is_string());
        EXPECT_TRUE(p["type"].is_string());
      }
    }
    ASSERT_TRUE(k["params"].is_array());
    for (const auto& p : k["params"]) {
      for (const char* key : {"name", "type", "default", "min", "max", "runtime", "description"}) {
        EXPECT_TRUE(p.contains(key)) << p.dump() << " has no " << key;
      }
      EXPECT_TRUE(p["name"].is_string());
      EXPECT_TRUE(p["type"].is_string());
      EXPECT_TRUE(p["min"].is_null() || p["min"].is_number()) << p.dump();
      EXPECT_TRUE(p["max"].is_null() || p["max"].is_number()) << p.dump();
      EXPECT_TRUE(p["runtime"].is_boolean());
      EXPECT_TRUE(p["description"].is_string());
    }
  }
  for (const auto& k : kKinds) EXPECT_TRUE(seen.count(k)) << k << " missing from plugins --json";
}

const nlohmann::json* find_kind(const nlohmann::json& j, const std::string& kind) {
  for (const auto& k : j["kinds"]) {
    if (k["kind"] == kind) return &k;
  }
  return nullptr;
}

const nlohmann::json* find_named(const nlohmann::json& list, const std::string& name) {
  for (const auto& e : list) {
    if (e["name"] == name) return &e;
  }
  return nullptr;
}

TEST(CliPlugins, JsonDescribesPortsAndParametersFaithfully) {
  const auto j = nlohmann::json::parse(run_tipcast({"plugins", "--json"}).out);
  const auto* gain = find_kind(j, "basic.gain");
  ASSERT_TRUE(gain);
  EXPECT_EQ((*gain)["inputs"], nlohmann::json::parse(R"([{"name": "in", "type": "scalar", "optional": false}])"));
  EXPECT_EQ((*gain)["outputs"], nlohmann::json::parse(R"([{"name": "out", "type": "scalar"}])"));
  const auto* g = find_named((*gain)["params"], "gain");
  ASSERT_TRUE(g);
  EXPECT_EQ((*g)["type"], "double");
  EXPECT_EQ((*g)["default"], 1.0);
  EXPECT_EQ((*g)["runtime"], true);
  EXPECT_TRUE((*g)["min"].is_null());

  const auto* signal = find_kind(j, "basic.signal");
  ASSERT_TRUE(signal);
  EXPECT_TRUE((*signal)["inputs"].empty());
  const auto* rate = find_named((*signal)["params"], "rate");
  ASSERT_TRUE(rate);
  EXPECT_EQ((*rate)["min"], 1e-3);
  EXPECT_EQ((*rate)["max"], 1e8);
  EXPECT_EQ((*rate)["runtime"], false);

  // Kinds whose outputs follow a parameter show them for the defaults.
  for (const std::string kind : {"basic.delay", "basic.decimator"}) {
    const auto* k = find_kind(j, kind);
    ASSERT_TRUE(k) << kind;
    EXPECT_EQ((*k)["outputs"], nlohmann::json::parse(R"([{"name": "out", "type": "scalar"}])")) << kind;
  }
  const auto* probe = find_kind(j, "basic.probe");
  ASSERT_TRUE(probe);
  EXPECT_EQ((*probe)["inputs"], nlohmann::json::parse(R"([{"name": "in", "type": "any", "optional": false}])"));
  const auto* throw_at = find_named((*probe)["params"], "throw_at");
  ASSERT_TRUE(throw_at);
  EXPECT_EQ((*throw_at)["type"], "int");
  EXPECT_EQ((*throw_at)["default"], -1);

  const auto* score = find_kind(j, "eval.score");
  ASSERT_TRUE(score);
  EXPECT_EQ((*score)["outputs"],
            nlohmann::json::parse(R"([{"name": "error", "type": "scalar"}, {"name": "rmse", "type": "scalar"}])"));
  ASSERT_EQ((*score)["inputs"].size(), 2u);
}

// Which inputs a node runs without (issue 19): `optional` on every input in --json, and
// "(optional)" before the description in the table. fusion.ekf needs none of its inputs
// connected (without the accelerometer its beam model steps it); basic.gain needs its one.
TEST(CliPlugins, SaysWhichInputsAreOptional) {
  const auto j = nlohmann::json::parse(run_tipcast({"plugins", "--json"}).out);
  for (const auto& k : j["kinds"]) {
    for (const auto& in : k["inputs"]) EXPECT_TRUE(in["optional"].is_boolean()) << k["kind"] << " " << in.dump();
  }
  const auto* ekf = find_kind(j, "fusion.ekf");
  ASSERT_TRUE(ekf);
  for (const char* name : {"accel", "camera", "velocity", "model", "model_acceleration", "delay"}) {
    const auto* in = find_named((*ekf)["inputs"], name);
    ASSERT_TRUE(in) << name;
    EXPECT_EQ((*in)["optional"], true) << name;
  }
  const auto* gain = find_kind(j, "basic.gain");
  ASSERT_TRUE(gain);
  EXPECT_EQ((*gain)["inputs"][0]["optional"], false);
  const auto text = run_tipcast({"plugins", "fusion.ekf"});
  ASSERT_EQ(text.exit_code, 0) << describe(text);
  EXPECT_NE(text.out.find("  in   camera         scalar     (optional) camera deflection"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("  in   accel          vector3    (optional) calibrated accelerometer"), std::string::npos) << text.out;
  const auto required = run_tipcast({"plugins", "basic.gain"});
  EXPECT_NE(required.out.find("  in   in             scalar     x\n"), std::string::npos) << required.out;
}

// Every parameter in the shared schema form (tipcast/describe_json.hpp, the one the
// server's /api/graph uses too): the fields of docs/cli.md#plugins and the rest of the schema, the
// struct group included.
TEST(CliPlugins, JsonParamsAreTheSharedSchema) {
  const auto j = nlohmann::json::parse(run_tipcast({"plugins", "--json"}).out);
  std::size_t n = 0;
  for (const auto& k : j["kinds"]) {
    for (const auto& p : k["params"]) {
      ++n;
      std::set<std::string> keys;
      for (const auto& [key, value] : p.items()) keys.insert(key);
      EXPECT_EQ(keys, (std::set<std::string>{"name", "type", "default", "min", "max", "choices", "unit", "runtime",
                                             "required", "path", "group", "description"}))
          << k["kind"] << " " << p.dump();
      EXPECT_TRUE(p["group"].is_string()) << p.dump();
      EXPECT_TRUE(p["path"].is_boolean()) << p.dump();
      EXPECT_TRUE(p["choices"].is_array()) << p.dump();
    }
  }
  EXPECT_GT(n, 50u);
}

TEST(CliPlugins, HumanTableListsEveryKindWithItsPortsAndParams) {
  const auto r = run_tipcast({"plugins"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto lines = lines_of(r.out);
  std::set<std::string> headings;
  for (const auto& l : lines) {
    if (!l.empty() && l[0] != ' ') headings.insert(l);
  }
  for (const auto& k : kKinds) EXPECT_TRUE(headings.count(k)) << k << " is not listed";
  for (const auto& h : headings) EXPECT_NE(h.find('.'), std::string::npos) << "not a kind heading: " << h;
  EXPECT_NE(r.out.find("\nbasic.gain\n  scalar gain and offset: y = gain * x + offset\n  plugin basic 0.1.0 ("),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("  in   in             scalar     x\n"), std::string::npos);
  EXPECT_NE(r.out.find("  out  out            scalar     gain * x + offset\n"), std::string::npos);
  EXPECT_NE(r.out.find("  param gain          double    default 1   [runtime]\n        multiplies the input\n"),
            std::string::npos);
  EXPECT_NE(r.out.find("  param rate          double    default 1000 [0.001, 1e+08] Hz\n"), std::string::npos);
  EXPECT_NE(r.out.find("{constant|step|sine|chirp|noise}"), std::string::npos);
  EXPECT_NE(r.out.find("  source: wakes itself from t = 0\n"), std::string::npos);
}

// --- graph ----------------------------------------------------------------------------

TEST(CliGraph, TextShowsNodesAndConnections) {
  Small s;
  const auto r = run_tipcast({"graph", s.file.string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_EQ(r.out,
            "pipeline small (realtime clock, 3 s, seed 4)\n"
            "rig (basic.signal)\n"
            "  out out          -> rig/out (scalar, 2 readers)\n"
            "fusion (basic.gain)\n"
            "  in  in           <- rig/out\n"
            "  out out          -> fusion/out (scalar, 1 readers)\n"
            "predictor (basic.delay)\n"
            "  in  in           <- fusion/out\n"
            "  out out          -> predictor/out (scalar, 1 readers)\n"
            "eval (eval.score)\n"
            "  in  value        <- predictor/out\n"
            "  in  reference    <- rig/out\n"
            "  out error        -> eval/error (scalar, 1 readers)\n"
            "  out rmse         -> eval/rmse (scalar, 0 readers)\n"
            "probe (basic.probe)\n"
            "  in  in           <- eval/error\n");
  EXPECT_EQ(r.err, "");
  const auto set = run_tipcast({"graph", s.file.string(), "--set", "args.seed=7"});
  EXPECT_NE(set.out.find("(realtime clock, 3 s, seed 7)"), std::string::npos) << set.out;
  // The shipped pipeline shows its documented nodes (docs/pipeline-file.md#the-shipped-pipelines).
  const auto def = run_tipcast({"graph", default_pipeline().string()});
  ASSERT_EQ(def.exit_code, 0) << describe(def);
  for (const std::string node : {"rig", "fusion", "predictor", "eval"}) {
    EXPECT_NE(def.out.find("\n" + node + " ("), std::string::npos) << node;
  }
}

TEST(CliGraph, DotIsADigraphWithEveryEdge) {
  Small s;
  const auto r = run_tipcast({"graph", s.file.string(), "--dot"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_EQ(r.out.rfind("digraph \"small\" {\n", 0), 0u) << r.out;
  EXPECT_EQ(r.out.substr(r.out.size() - 2), "}\n");
  for (const std::string node : {"rig", "fusion", "predictor", "eval", "probe"}) {
    EXPECT_NE(r.out.find("  \"" + node + "\" [label=\"" + node + "\\n"), std::string::npos) << node;
  }
  std::size_t edges = 0;
  for (const auto& l : lines_of(r.out)) edges += l.find(" -> ") != std::string::npos ? 1 : 0;
  EXPECT_EQ(edges, 5u) << r.out;
  EXPECT_NE(r.out.find("\"eval\" -> \"probe\" [label=\"eval/error -> in\\nscalar\"];"), std::string::npos);
  const auto def = run_tipcast({"graph", default_pipeline().string(), "--dot"});
  ASSERT_EQ(def.exit_code, 0) << describe(def);
  EXPECT_EQ(def.out.rfind("digraph \"default\" {\n", 0), 0u) << def.out;
  EXPECT_NE(def.out.find(" -> "), std::string::npos) << def.out;
  EXPECT_NE(r.out.find("\"rig\" -> \"fusion\" [label=\"rig/out -> in\\nscalar\"];"), std::string::npos);
  EXPECT_NE(r.out.find("\"predictor\" -> \"eval\" [label=\"predictor/out -> value\\nscalar\"];"), std::string::npos);
  EXPECT_NE(r.out.find("\"rig\" -> \"eval\" [label=\"rig/out -> reference\\nscalar\"];"), std::string::npos);
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// An output that cannot be written fails before the run starts (it used to fail after the
// whole run, with no reason), with the system's reason.
TEST(CliManners, AnUnwritableSummaryFailsBeforeTheRun) {
  TempDir tmp;
  write_file(tmp / "long.yaml",
             "name: long\nclock: realtime\nduration: 600\nnodes:\n"
             "  rig: {kind: basic.signal, params: {rate: 100}}\n");
  const auto missing = run_tipcast({"run", (tmp / "long.yaml").string(), "--no-server", "--summary-json",
                                    (tmp / "no_such_dir" / "s.json").string()});
  EXPECT_EQ(missing.exit_code, 2) << describe(missing);
  EXPECT_EQ(missing.err, "tipcast: error: --summary-json " + (tmp / "no_such_dir" / "s.json").string() +
                             ": cannot write the summary: directory '" + (tmp / "no_such_dir").string() +
                             "' does not exist\n");
  const auto dir = run_tipcast({"run", (tmp / "long.yaml").string(), "--no-server", "--summary-json", tmp.path().string()});
  EXPECT_EQ(dir.exit_code, 2) << describe(dir);
  EXPECT_NE(dir.err.find("cannot write the summary: it is a directory"), std::string::npos) << describe(dir);
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

constexpr const char* kShortRecorded = "name: short\nclock: fast\nduration: 0.5\nnodes:\n"
                                       "  rig: {kind: basic.signal, params: {rate: 100}}\n";

// An output directory that cannot be made fails before the run, with the system's reason
// (refusing an existing recording is CliRecording.ExistingRecordingIsRefusedUnlessOverwrite).
TEST(CliManners, AnUncreatableRecordingSaysWhy) {
  TempDir tmp;
  write_file(tmp / "p.yaml", kShortRecorded);
  write_file(tmp / "file", "x\n");
  const auto r = run_fast(tmp / "p.yaml", {"--record", (tmp / "file" / "rec").string()});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_NE(r.err.find("cannot create recording directory: Not a directory"), std::string::npos) << describe(r);
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// An eval node knows the unit of what it scores: a velocity's RMSE is printed in m/s (it
// was "mm"), a deflection's still in mm; the summary carries the unit.
TEST(CliManners, EvalResultsArePrintedInTheirOwnUnit) {
  TempDir tmp;
  const auto r = run_tipcast({"run", (source_dir() / "pipelines" / "thesis" / "encoder_tests.yaml").string(), "--fast",
                              "--no-server", "--duration", "2", "--summary-json", (tmp / "s.json").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const auto line_of = [&](const std::string& prefix) {
    for (const auto& l : lines_of(r.err)) {
      if (l.find(prefix) != std::string::npos) return l;
    }
    return std::string();
  };
  const std::string velocity = line_of("eval_velocity: rmse ");
  EXPECT_NE(velocity.find(" m/s, max "), std::string::npos) << velocity;
  EXPECT_EQ(velocity.find("mm"), std::string::npos) << velocity;
  const std::string position = line_of("eval_position: rmse ");
  EXPECT_NE(position.find(" mm, max "), std::string::npos) << position;
  const auto j = read_json(tmp / "s.json");
  EXPECT_EQ(j["metrics"]["eval_velocity"]["unit"], "m/s") << j["metrics"].dump();
  EXPECT_EQ(j["metrics"]["eval_position"]["unit"], "m");
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// tipcast's processes load neither OpenCV's imgcodecs nor GDAL (which Debian's imgcodecs and
// videoio link, with ~120 libraries): frames
// go through libpng, and the camera's videoio is loaded only when a camera opens. The
// dynamic loader's own account (LD_DEBUG=files) lists every object the process loads.
TEST(CliManners, EveryPluginLoadsWithoutGdalOrOpenCvCodecs) {
  const auto r = run_tipcast({"plugins"}, {{"LD_DEBUG", "files"}});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_NE(r.err.find("libtipcast_devices.so"), std::string::npos) << "the loader's account is missing:\n" << r.err.substr(0, 2000);
  EXPECT_NE(r.err.find("libtipcast_vision.so"), std::string::npos);
  // (A BLAS still comes, with LAPACK, through opencv_core itself: signals cope with its threads.)
  for (const std::string lib : {"libgdal", "libopencv_imgcodecs", "libopencv_videoio", "libarmadillo", "libhdf5"}) {
    EXPECT_EQ(r.err.find("file=" + lib), std::string::npos) << lib << " was loaded";
  }
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// `validate` refuses what `run` would: device nodes on a pipeline written with `clock: fast`.
TEST(CliManners, ValidateRefusesDeviceNodesOnAFastClockFile) {
  TempDir tmp;
  std::string text = read_file(source_dir() / "pipelines" / "live" / "mflm.yaml");
  const auto at = text.find("\nclock: realtime");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("\nclock: realtime").size(), "\nclock: fast");
  write_file(tmp / "mflm_fast.yaml", text);
  const auto r = run_tipcast({"validate", (tmp / "mflm_fast.yaml").string()});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_NE(r.err.find("talks to real hardware and needs the realtime clock"), std::string::npos) << describe(r);
  const auto as_shipped = run_tipcast({"validate", (source_dir() / "pipelines" / "live" / "mflm.yaml").string()});
  EXPECT_EQ(as_shipped.exit_code, 0) << describe(as_shipped);
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// Paths on the command line are relative to the current directory, paths written in a
// pipeline file to that file's folder: `--record rec` then `--set replay.dir=rec` from the
// same directory replays what was recorded (the replay used to look for FILE_DIR/rec).
TEST(CliManners, CommandLinePathsAreRelativeToTheCurrentDirectory) {
  TempDir tmp;
  write_file(tmp / "source.yaml", kShortRecorded);
  write_file(tmp / "pipes" / "replay.yaml",
             "name: replayed\nclock: fast\nduration: 0.5\nargs: {dir: in_file}\nnodes:\n"
             "  replay: {kind: replay.recording, params: {dir: \"${dir}\"}}\n"
             "  probe: {kind: basic.probe, inputs: {in: rig/out}}\n");
  const auto in = [&](const std::string& commands) {
    return run_command("/bin/sh", {"-c", "cd \"$1\" && " + commands, tipcast_binary().string(), tmp.path().string()});
  };
  const std::string quiet = " --no-server --quiet --fast";
  ASSERT_EQ(in("\"$0\" run source.yaml --record rec" + quiet).exit_code, 0);
  for (const std::string set : {"replay.dir=rec", "args.dir=rec"}) {
    const auto r = in("\"$0\" run pipes/replay.yaml --set " + set + quiet + " --summary-json s.json");
    EXPECT_EQ(r.exit_code, 0) << set << ": " << describe(r);
    EXPECT_EQ(read_json(tmp / "s.json")["nodes"]["probe"]["in"], 51) << set;
  }
  // Written in the file, `in_file` is pipes/in_file, whatever the current directory.
  ASSERT_EQ(in("\"$0\" run source.yaml --record pipes/in_file" + quiet).exit_code, 0);
  const auto from_file = run_command("/bin/sh", {"-c", "cd / && \"$0\" run \"$1\"" + quiet, tipcast_binary().string(),
                                                 (tmp / "pipes" / "replay.yaml").string()});
  EXPECT_EQ(from_file.exit_code, 0) << describe(from_file);
}

}  // namespace
}  // namespace cli_test

namespace cli_test {
namespace {

// `--record R --overwrite` on a run that replays R would delete its own input first.
TEST(CliManners, OverwriteRefusesTheRecordingTheRunReplays) {
  TempDir tmp;
  write_file(tmp / "source.yaml", kShortRecorded);
  ASSERT_EQ(run_fast(tmp / "source.yaml", {"--record", (tmp / "rec").string()}).exit_code, 0);
  write_file(tmp / "replay.yaml", "name: replayed\nclock: fast\nduration: 0.5\nnodes:\n"
                                  "  replay: {kind: replay.recording, params: {dir: rec}}\n");
  const auto r = run_fast(tmp / "replay.yaml", {"--record", (tmp / "rec").string(), "--overwrite"});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_NE(r.err.find("node 'replay' replays that recording"), std::string::npos) << describe(r);
  EXPECT_EQ(read_csv(tmp / "rec" / "rig.out.csv").size(), 1u + 51u) << "the recording was touched";
}

}  // namespace
}  // namespace cli_test
