// tipcast/graph.hpp: building and checking a graph against the real basic, eval and replay
// plugins; every problem reported at once with its position.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <set>

#include "core_helpers.hpp"
#include "tipcast/recording.hpp"

using namespace tipcast;
using namespace tipcast_core_test;
using ::testing::HasSubstr;

namespace {

struct LineCol {
  int line = 0, column = 0;
  bool operator==(const LineCol&) const = default;
};
std::ostream& operator<<(std::ostream& os, const LineCol& p) { return os << p.line << ":" << p.column; }
LineCol lc(const SourcePos& p) { return {p.line, p.column}; }

/// 1-based line and column of the first occurrence of `needle`.
LineCol where(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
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

const Diagnostic& find(const std::vector<Diagnostic>& items, const std::string& text) {
  const Diagnostic* found = nullptr;
  std::string all;
  for (const auto& d : items) {
    all += d.str() + "\n";
    if (d.message.find(text) != std::string::npos) {
      if (found) throw std::runtime_error("two diagnostics contain: " + text);
      found = &d;
    }
  }
  if (!found) throw std::runtime_error("no diagnostic contains: " + text + "\n" + all);
  return *found;
}

std::string text_of(const std::vector<Diagnostic>& items) {
  std::string all;
  for (const auto& d : items) all += d.str() + "\n";
  return all;
}

const char* kChain =
    "seed: 5\n"
    "nodes:\n"
    "  sig:\n"
    "    kind: basic.signal\n"
    "    params: {shape: step, amplitude: 2, rate: 100}\n"
    "  gain:\n"
    "    kind: basic.gain\n"
    "    params: {gain: 3}\n"
    "    inputs: {in: sig/out}\n"
    "  probe:\n"
    "    kind: basic.probe\n"
    "    inputs:\n"
    "      in: {from: gain/out, queue: {size: 4, policy: drop_oldest}}\n"
    "  probe2:\n"
    "    kind: basic.probe\n"
    "    inputs: {in: sig/out}\n";

}  // namespace

TEST(CoreGraph, BuildsNodesTopicsAndSubscriptions) {
  const Graph g = build(kChain);
  ASSERT_EQ(g.nodes.size(), 4u);
  ASSERT_GE(g.topics.size(), 3u);
  EXPECT_EQ(g.topics[0].name, kEventsTopic);
  EXPECT_EQ(g.topics[0].name, "runtime/events");
  EXPECT_EQ(g.topics[0].type, MessageType::event);
  EXPECT_EQ(g.topics[0].producer, -1);

  const int sig = g.find_node("sig"), gain = g.find_node("gain"), probe = g.find_node("probe");
  ASSERT_GE(sig, 0);
  ASSERT_GE(gain, 0);
  ASSERT_GE(probe, 0);
  EXPECT_EQ(g.find_node("nope"), -1);
  EXPECT_EQ(g.nodes[sig].kind->descriptor->kind, std::string("basic.signal"));
  EXPECT_EQ(g.nodes[sig].kind->plugin, "basic");

  // Topics are named NODE/OUTPUT.
  const int sig_out = g.find_topic("sig/out"), gain_out = g.find_topic("gain/out");
  ASSERT_GE(sig_out, 0);
  ASSERT_GE(gain_out, 0);
  EXPECT_EQ(g.find_topic("probe/out"), -1);
  EXPECT_EQ(g.topics[sig_out].producer, sig);
  EXPECT_EQ(g.topics[sig_out].type, MessageType::scalar);
  EXPECT_EQ(g.nodes[sig].output_topics, std::vector<int>{sig_out});
  std::set<std::string> names;
  for (const auto& t : g.topics) {
    names.insert(t.name);
    if (t.producer >= 0) {
      const auto& n = g.nodes[t.producer];
      bool named = false;
      for (const auto& o : n.spec.outputs()) named |= t.name == n.name + "/" + o.name;
      EXPECT_TRUE(named) << t.name;
    }
  }
  EXPECT_EQ(names.size(), g.topics.size());  // unique

  ASSERT_EQ(g.topics[sig_out].subscribers.size(), 2u);
  EXPECT_EQ(g.topics[sig_out].subscribers[0].node, gain);
  EXPECT_EQ(g.topics[sig_out].subscribers[0].input, 0);
  EXPECT_EQ(g.topics[sig_out].subscribers[1].node, g.find_node("probe2"));
  ASSERT_EQ(g.nodes[gain].inputs.size(), 1u);
  EXPECT_EQ(g.nodes[gain].inputs[0].topic, sig_out);
  EXPECT_EQ(g.nodes[gain].inputs[0].queue_size, 1024u);  // the port's default
  EXPECT_EQ(g.nodes[gain].inputs[0].policy, QueuePolicy::block);
  EXPECT_EQ(g.nodes[probe].inputs[0].topic, gain_out);
  EXPECT_EQ(g.nodes[probe].inputs[0].queue_size, 4u);  // the pipeline's queue settings
  EXPECT_EQ(g.nodes[probe].inputs[0].policy, QueuePolicy::drop_oldest);

  // Parameter values: defaults for the rest, normalised (int 3 -> double 3.0).
  EXPECT_EQ(g.nodes[gain].param_values.at("gain"), ParamValue{3.0});
  EXPECT_EQ(g.nodes[gain].param_values.at("offset"), ParamValue{0.0});
  EXPECT_EQ(g.nodes[sig].param_values.at("shape"), ParamValue{std::string("step")});
  EXPECT_EQ(g.nodes[sig].param_values.at("rate"), ParamValue{100.0});
  EXPECT_EQ(g.nodes[sig].param_values.size(), g.nodes[sig].spec.params().size());
  EXPECT_EQ(g.config.seed, 5u);
}

TEST(CoreGraph, TypedPortsFollowParameters) {
  const Graph g = build(
      "nodes:\n"
      "  sig: {kind: basic.signal}\n"
      "  d: {kind: basic.delay, params: {type: scalar}, inputs: {in: sig/out}}\n"
      "  dec: {kind: basic.decimator, params: {type: scalar, factor: 2}, inputs: {in: d/out}}\n");
  const int dec_out = g.find_topic("dec/out");
  ASSERT_GE(dec_out, 0);
  EXPECT_EQ(g.topics[dec_out].type, MessageType::scalar);
}

TEST(CoreGraph, AllProblemsAtOnceWithPositions) {
  const std::string text =
      "nodes:\n"
      "  sig:\n"
      "    kind: basic.signl\n"
      "  gain:\n"
      "    kind: basic.gain\n"
      "    params: {gain: abc, gian: 2}\n"
      "    inputs: {in: nowhere/out}\n"
      "  gain2:\n"
      "    kind: basic.gain\n"
      "    params: {offset: 1}\n"
      "    inputs: {inn: gain/out}\n"
      "  dec:\n"
      "    kind: basic.decimator\n"
      "    params: {factor: 0, type: vector4}\n"
      "  probe:\n"
      "    kind: basic.probe\n"
      "    inputs: {in: gain2/outt}\n"
      "  sig2:\n"
      "    kind: basic.signal\n"
      "    params: {shape: sin, frequency: -1}\n";
  const auto errors = build_errors(text);
  EXPECT_EQ(lc(find(errors, "unknown kind 'basic.signl'").pos), where(text, "basic.signl"));
  EXPECT_EQ(find(errors, "unknown kind").message, "unknown kind 'basic.signl'; did you mean 'basic.signal'?");
  EXPECT_EQ(lc(find(errors, "gain.gain' expects double").pos), where(text, "abc"));
  const Diagnostic& gian = find(errors, "no parameter 'gian'");
  EXPECT_EQ(gian.message, "node 'gain' (basic.gain) has no parameter 'gian'; did you mean 'gain'?");
  EXPECT_EQ(lc(gian.pos), where(text, "2}"));
  EXPECT_EQ(lc(find(errors, "unknown node 'nowhere'").pos), where(text, "nowhere/out"));
  const Diagnostic& inn = find(errors, "no input 'inn'");
  EXPECT_THAT(inn.message, HasSubstr("(inputs: in)"));
  EXPECT_THAT(inn.message, HasSubstr("did you mean 'in'?"));
  EXPECT_EQ(lc(inn.pos), where(text, "gain/out}"));
  EXPECT_EQ(lc(find(errors, "input 'in' of node 'gain2' (basic.gain) is not connected").pos), where(text, "gain2:"));
  EXPECT_EQ(lc(find(errors, "dec.factor' must be at least 1, got 0").pos), where(text, "0, type"));
  EXPECT_EQ(lc(find(errors, "dec.type' must be one of").pos), where(text, "vector4"));
  const Diagnostic& outt = find(errors, "has no output 'outt'");
  EXPECT_EQ(outt.message, "node 'gain2' has no output 'outt' (outputs: out); did you mean 'out'?");
  EXPECT_EQ(lc(outt.pos), where(text, "gain2/outt"));
  EXPECT_EQ(lc(find(errors, "sig2.shape' must be one of").pos), where(text, "sin,"));
  EXPECT_EQ(lc(find(errors, "sig2.frequency' must be at least 0, got -1").pos), where(text, "-1}"));
  EXPECT_EQ(lc(find(errors, "input 'in' of node 'dec' (basic.decimator) is not connected").pos), where(text, "dec:"));
  EXPECT_EQ(errors.size(), 12u);
  for (const auto& e : errors) EXPECT_EQ(e.pos.file, "test.yaml");
}

TEST(CoreGraph, ConfigurationFailedCarriesEveryDiagnostic) {
  try {
    build("nodes:\n  a: {kind: basic.gian}\n  b: {kind: basic.prob}\n");
    FAIL() << "built";
  } catch (const ConfigurationFailed& e) {
    ASSERT_EQ(e.diagnostics().items().size(), 2u);
    EXPECT_EQ(std::string(e.what()),
              "test.yaml:2:13: error: unknown kind 'basic.gian'; did you mean 'basic.gain'?\n"
              "test.yaml:3:13: error: unknown kind 'basic.prob'; did you mean 'basic.probe'?\n");
  }
}

TEST(CoreGraph, UnknownKindSuggestsOnlyCloseNames) {
  auto message = [](const std::string& kind) {
    const auto errors = build_errors("nodes:\n  a: {kind: " + kind + "}\n");
    return errors.size() == 1 ? errors[0].message : std::string("?");
  };
  EXPECT_EQ(message("gain"), "unknown kind 'gain'; did you mean 'basic.gain'?");
  EXPECT_EQ(message("basic.dely"), "unknown kind 'basic.dely'; did you mean 'basic.delay'?");
  EXPECT_EQ(message("eval.scores"), "unknown kind 'eval.scores'; did you mean 'eval.score'?");
  EXPECT_EQ(message("totally.different"), "unknown kind 'totally.different'");
}

TEST(CoreGraph, TypeMismatchIsRefused) {
  const std::string text =
      "nodes:\n"
      "  sig: {kind: basic.signal}\n"
      "  dec:\n"
      "    kind: basic.decimator\n"
      "    params: {type: vector3}\n"
      "    inputs: {in: sig/out}\n";
  const auto errors = build_errors(text);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "type mismatch: 'sig/out' is scalar, input 'dec/in' takes vector3");
  EXPECT_EQ(lc(errors[0].pos), where(text, "sig/out}"));
  // An `any` input takes every type.
  EXPECT_NO_THROW(build("nodes:\n  sig: {kind: basic.signal}\n  p: {kind: basic.probe, inputs: {in: runtime/events}}\n"));
}

TEST(CoreGraph, CycleIsRefusedUnlessThroughADelay) {
  const std::string cycle =
      "nodes:\n"
      "  sig: {kind: basic.signal}\n"
      "  score:\n"
      "    kind: eval.score\n"
      "    inputs: {value: sig/out, reference: gain/out}\n"
      "  gain:\n"
      "    kind: basic.gain\n"
      "    inputs: {in: score/error}\n";
  const auto errors = build_errors(cycle);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "cycle through nodes score, gain is not broken by a delay node (insert a basic.delay)");
  EXPECT_EQ(lc(errors[0].pos), where(cycle, "score:"));

  const std::string self_loop = "nodes:\n  g: {kind: basic.gain, inputs: {in: g/out}}\n";
  EXPECT_THAT(build_errors(self_loop).at(0).message, HasSubstr("cycle through nodes g "));

  const std::string broken =
      "nodes:\n"
      "  sig: {kind: basic.signal, params: {rate: 100}}\n"
      "  score:\n"
      "    kind: eval.score\n"
      "    inputs: {value: sig/out, reference: delay/out}\n"
      "  delay:\n"
      "    kind: basic.delay\n"
      "    params: {delay: 0.001}\n"
      "    inputs: {in: score/error}\n";
  EXPECT_TRUE(build_errors(broken).empty());
  // And the loop runs: the delay's output at t depends only on inputs before t.
  Runtime rt(build(broken), fast(0.5));
  const RunResult r = rt.run();
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_EQ(stats_of(r, "sig").out, 51u);
}

TEST(CoreGraph, ConfigureErrorPointsAtTheParameter) {
  tipcast_test::TempDir tmp;
  const std::string text =
      "nodes:\n"
      "  replay:\n"
      "    kind: replay.recording\n"
      "    params:\n"
      "      speed: 2\n"
      "      dir: " + (tmp / "no-such-recording").string() + "\n";
  const auto errors = build_errors(text);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_THAT(errors[0].message, HasSubstr("node 'replay': "));
  EXPECT_THAT(errors[0].message, HasSubstr("meta.yaml not found"));
  EXPECT_EQ(lc(errors[0].pos), where(text, tmp.path().string()));
}

TEST(CoreGraph, DuplicateTopicIsRefused) {
  tipcast_test::TempDir tmp;
  {
    RecordingMeta meta;
    meta.pipeline = "p";
    meta.topics = {{"rig/voltage", MessageType::scalar, ""}};
    RecordingWriter w((tmp / "rec").string(), meta);
  }
  const std::string dir = (tmp / "rec").string();
  const std::string text =
      "nodes:\n"
      "  a: {kind: replay.recording, params: {dir: " + dir + "}}\n"
      "  b: {kind: replay.recording, params: {dir: " + dir + "}}\n";
  const auto errors = build_errors(text);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "topic 'rig/voltage' of node 'b' is already published");
  EXPECT_EQ(lc(errors[0].pos), where(text, "b:"));
  // One replay publishes the recorded topic under its original name.
  const Graph g = build("nodes:\n  a: {kind: replay.recording, params: {dir: " + dir + "}}\n");
  EXPECT_GE(g.find_topic("rig/voltage"), 0);
  EXPECT_EQ(g.find_topic("a/rig/voltage"), -1);
}

TEST(CoreGraph, NodeSeedIsDeterministicAndPerNode) {
  EXPECT_EQ(node_seed(1, "rig"), node_seed(1, "rig"));
  EXPECT_NE(node_seed(1, "rig"), node_seed(1, "rig2"));
  EXPECT_NE(node_seed(1, "rig"), node_seed(2, "rig"));
  EXPECT_NE(node_seed(1, "ab"), node_seed(1, "ba"));
  EXPECT_NE(node_seed(0, ""), 0u);
  // Pinned: a change would silently change every seeded noise sequence, so recordings and
  // published results could no longer be reproduced.
  EXPECT_EQ(node_seed(1, "rig"), 15020779501544970644ULL);
  std::set<std::uint64_t> seen;
  for (std::uint64_t s = 0; s < 8; ++s) {
    for (const char* name : {"rig", "fusion", "predictor", "eval", "a", "b"}) seen.insert(node_seed(s, name));
  }
  EXPECT_EQ(seen.size(), 48u);

  const Graph g1 = build(kChain);
  const Graph g2 = build(kChain);
  for (const auto& n : g1.nodes) {
    EXPECT_EQ(n.seed, node_seed(5, n.name)) << n.name;
    EXPECT_EQ(n.seed, g2.nodes[g2.find_node(n.name)].seed);
  }
  // Stable across unrelated edits: adding a node does not move the others' seeds.
  const Graph g3 = build(std::string(kChain) + "  extra: {kind: basic.signal}\n");
  EXPECT_EQ(g3.nodes[g3.find_node("sig")].seed, g1.nodes[g1.find_node("sig")].seed);
}

// A node that cannot be built does not stop the checks of the rest of the graph (issue
// 16): what depends on it is not reported again, everything else is.
TEST(CoreGraph, ANodeThatCannotBeBuiltHidesOnlyItsConsequences) {
  tipcast_test::TempDir tmp;
  const std::string text =
      "nodes:\n"
      "  replay:\n"
      "    kind: replay.recording\n"
      "    params: {dir: " + (tmp / "no-such-recording").string() + ", topics: [rig/voltage, rig/accel]}\n"
      "  gain: {kind: basic.gain, inputs: {in: rig/voltage}}\n"
      "  p1: {kind: basic.probe, inputs: {in: rig/accel}}\n"
      "  p2: {kind: basic.probe, inputs: {in: rigg/accel}}\n"
      "  p3: {kind: basic.probe, inputs: {in: rig/acel}}\n"
      "  g2: {kind: basic.gian, inputs: {in: gane/out}}\n"
      "  dec: {kind: basic.decimator, params: {factor: 0}, inputs: {in: gain/out}}\n"
      "  p4: {kind: basic.probe, inputs: {in: dec/out}}\n";
  const auto errors = build_errors(text);
  EXPECT_THAT(find(errors, "node 'replay': ").message, HasSubstr("meta.yaml not found"));
  EXPECT_EQ(lc(find(errors, "node 'replay': ").pos), where(text, tmp.path().string()));
  // A topic the replay lists would have been published: not an error of its own.
  // A source that is not in the file is, with the closest existing name.
  const Diagnostic& rigg = find(errors, "'rigg'");
  EXPECT_EQ(rigg.message, "input 'in' of node 'p2' refers to unknown node 'rigg'; did you mean 'rig/accel'?");
  EXPECT_EQ(lc(rigg.pos), where(text, "rigg/accel"));
  // The replay would not have published a topic it does not list.
  const Diagnostic& acel = find(errors, "rig/acel");
  EXPECT_EQ(acel.message, "input 'in' of node 'p3' refers to unknown topic 'rig/acel'; did you mean 'rig/accel'?");
  EXPECT_EQ(lc(acel.pos), where(text, "rig/acel"));
  // An unknown kind's inputs are still checked.
  EXPECT_EQ(lc(find(errors, "unknown kind 'basic.gian'").pos), where(text, "basic.gian"));
  const Diagnostic& gane = find(errors, "'gane'");
  EXPECT_EQ(gane.message, "input 'in' of node 'g2' refers to unknown node 'gane'; did you mean 'gain'?");
  // A refused parameter: its node's outputs (dec/out) are not reported missing.
  EXPECT_EQ(lc(find(errors, "dec.factor' must be at least 1").pos), where(text, "0}"));
  EXPECT_EQ(errors.size(), 6u);
}

// replay_compare.yaml's case: the replay's required `dir` is missing, and the twelve
// inputs that take its topics are consequences, not causes.
TEST(CoreGraph, RefusedParametersOfAReplayAreTheOnlyError) {
  const std::string text =
      "nodes:\n"
      "  replay:\n"
      "    kind: replay.recording\n"
      "    params: {topics: [rig/voltage, rig/truth]}\n"
      "  gain: {kind: basic.gain, inputs: {in: rig/voltage}}\n"
      "  score: {kind: eval.score, inputs: {value: gain/out, reference: rig/truth}}\n"
      "  p: {kind: basic.probe, inputs: {in: rig/voltage}}\n";
  const auto errors = build_errors(text);
  ASSERT_EQ(errors.size(), 1u) << text_of(errors);
  EXPECT_EQ(errors[0].message, "node 'replay' (replay.recording) needs parameter 'dir'");
  EXPECT_EQ(lc(errors[0].pos), where(text, "replay:"));
}

// A replay that lists no topics would have published every topic of its recording: when
// the recording cannot be read, a reference to a source that is not in the file may be
// one of them, and is reported only where it looks like a typo (close to a node's name, or
// to a source more references use).
TEST(CoreGraph, UnknownTopicsOfAnUnreadableRecordingReportOnlyTypos) {
  tipcast_test::TempDir tmp;
  const std::string text =
      "nodes:\n"
      "  replay: {kind: replay.recording, params: {dir: " + (tmp / "missing").string() + "}}\n"
      "  gain: {kind: basic.gain, inputs: {in: rig/voltage}}\n"
      "  p1: {kind: basic.probe, inputs: {in: rig/accel}}\n"
      "  p2: {kind: basic.probe, inputs: {in: rigg/accel}}\n"
      "  p3: {kind: basic.probe, inputs: {in: imu/accel}}\n"
      "  p4: {kind: basic.probe, inputs: {in: gian/out}}\n";
  const auto errors = build_errors(text);
  EXPECT_THAT(find(errors, "node 'replay': ").message, HasSubstr("meta.yaml not found"));
  EXPECT_EQ(find(errors, "'rigg'").message, "input 'in' of node 'p2' refers to unknown node 'rigg'; did you mean 'rig'?");
  EXPECT_EQ(lc(find(errors, "'rigg'").pos), where(text, "rigg/accel"));
  EXPECT_EQ(find(errors, "'gian'").message, "input 'in' of node 'p4' refers to unknown node 'gian'; did you mean 'gain'?");
  EXPECT_EQ(errors.size(), 3u);  // rig/* and imu/accel may be recorded topics
}

// Port types that follow a parameter are unknown while the node is not configured: no
// type mismatch is reported against the default type.
TEST(CoreGraph, NoTypeMismatchAgainstANodeThatWasNotConfigured) {
  tipcast_test::TempDir tmp;
  {
    RecordingMeta meta;
    meta.pipeline = "p";
    meta.topics = {{"rig/accel", MessageType::vector3, ""}};
    RecordingWriter w((tmp / "rec").string(), meta);
  }
  const std::string text =
      "nodes:\n"
      "  replay: {kind: replay.recording, params: {dir: " + (tmp / "rec").string() + "}}\n"
      "  d: {kind: basic.delay, params: {type: vector3, delay: -1}, inputs: {in: rig/accel}}\n";
  const auto errors = build_errors(text);
  ASSERT_EQ(errors.size(), 1u) << text_of(errors);
  EXPECT_EQ(errors[0].message, "parameter 'd.delay' must be at least 1e-09, got -1");
}

// A cycle is reported together with the other problems, not only when there are none.
TEST(CoreGraph, CycleIsReportedBesideOtherErrors) {
  const std::string text =
      "nodes:\n"
      "  sig: {kind: basic.signal}\n"
      "  score: {kind: eval.score, inputs: {value: sig/out, reference: gain/out}}\n"
      "  gain: {kind: basic.gain, inputs: {in: score/error}}\n"
      "  p: {kind: basic.prob}\n";
  const auto errors = build_errors(text);
  ASSERT_EQ(errors.size(), 2u);
  EXPECT_EQ(find(errors, "cycle").message, "cycle through nodes score, gain is not broken by a delay node (insert a basic.delay)");
  EXPECT_EQ(lc(find(errors, "unknown kind").pos), where(text, "basic.prob"));
}
