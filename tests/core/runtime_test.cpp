// tipcast/runtime.hpp: delivery order, queues, non-finite values, error policies,
// parameter changes and stops from other threads, realtime pacing, counters.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <thread>

#include "core_helpers.hpp"
#include "tipcast/summary.hpp"

using namespace tipcast;
using namespace tipcast_core_test;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

namespace {

/// One observed delivery, with the payload's bits so that comparisons are exact.
struct Seen {
  std::string topic;
  Time t = 0, t_avail = 0, now = 0;
  std::uint64_t seq = 0;
  std::uint64_t bits = 0;
  std::string text;
  bool operator==(const Seen&) const = default;
};

std::vector<Seen>* attach(Runtime& rt, std::vector<Seen>& out) {
  rt.add_observer([&out, &rt](int, const Topic& topic, const Message& m) {
    Seen s{topic.name, m.t, m.t_avail, rt.now(), m.seq, 0, {}};
    if (const auto* v = std::get_if<Scalar>(&m.payload)) s.bits = std::bit_cast<std::uint64_t>(v->value);
    if (const auto* e = std::get_if<Event>(&m.payload)) s.text = e->str();
    out.push_back(std::move(s));
  });
  return &out;
}

std::vector<Seen> only(const std::vector<Seen>& all, const std::string& topic) {
  std::vector<Seen> out;
  for (const auto& s : all) {
    if (s.topic == topic) out.push_back(s);
  }
  return out;
}

double value(const Seen& s) { return std::bit_cast<double>(s.bits); }

/// Waits up to 20 s for a condition; returns whether it came true.
template <class F>
bool eventually(F&& condition) {
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!condition()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

const char* kTwoSources =
    "seed: 3\n"
    "nodes:\n"
    "  a: {kind: basic.signal, params: {shape: noise, rate: 1000}}\n"
    "  b: {kind: basic.signal, params: {shape: noise, rate: 1000}}\n"
    "  ga: {kind: basic.gain, params: {gain: 2}, inputs: {in: a/out}}\n"
    "  d: {kind: basic.delay, params: {delay: 0.0005}, inputs: {in: b/out}}\n"
    "  dec: {kind: basic.decimator, params: {factor: 3}, inputs: {in: ga/out}}\n";

std::vector<Seen> run_observed(const std::string& yaml, const RunOptions& options, RunResult* result = nullptr) {
  Runtime rt(build(yaml), options);
  std::vector<Seen> seen;
  attach(rt, seen);
  RunResult r = rt.run();
  EXPECT_TRUE(r.ok) << r.error;
  if (result) *result = std::move(r);
  return seen;
}

}  // namespace

TEST(CoreRuntime, TwoRunsAreIdentical) {
  const auto first = run_observed(kTwoSources, fast(0.2));
  const auto second = run_observed(kTwoSources, fast(0.2));
  ASSERT_GT(first.size(), 800u);
  EXPECT_EQ(first, second);
  // Different nodes draw different noise (their seeds differ), the same node the same noise.
  const auto a = only(first, "a/out"), b = only(first, "b/out");
  ASSERT_EQ(a.size(), b.size());
  std::size_t same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += a[i].bits == b[i].bits;
  EXPECT_EQ(same, 0u);
  // A different pipeline seed gives different noise.
  std::string reseeded = kTwoSources;
  reseeded.replace(reseeded.find("seed: 3"), 7, "seed: 4");
  EXPECT_NE(only(run_observed(reseeded, fast(0.2)), "a/out")[1].bits, a[1].bits);
}

TEST(CoreRuntime, SameTimeMessagesHaveAFixedOrder) {
  const auto seen = run_observed(kTwoSources, fast(0.1));
  // At every millisecond: a/out, b/out (sources in file order), then what they caused, in
  // the order it was published; the delayed copy half a millisecond later.
  std::map<Time, std::vector<std::string>> at;
  for (const auto& s : seen) at[s.t_avail].push_back(s.topic);
  ASSERT_EQ(at.size(), 201u);  // 0, 0.5, 1, ... 100 ms
  for (const auto& [t, topics] : at) {
    const std::int64_t half_ms = t / 500'000;
    ASSERT_EQ(t % 500'000, 0) << format_time(t);
    if (half_ms % 2 == 1) {
      EXPECT_EQ(topics, std::vector<std::string>{"d/out"}) << format_time(t);
      continue;
    }
    std::vector<std::string> expected = {"a/out", "b/out", "ga/out"};
    if ((half_ms / 2) % 3 == 0) expected.push_back("dec/out");
    EXPECT_EQ(topics, expected) << format_time(t);
  }
  // The order follows the file, not names or addresses: list b first and b comes first.
  std::string swapped = kTwoSources;
  const std::string a_line = "  a: {kind: basic.signal, params: {shape: noise, rate: 1000}}\n";
  swapped.erase(swapped.find(a_line), a_line.size());
  swapped.insert(swapped.find("  ga:"), a_line);
  const auto swapped_seen = run_observed(swapped, fast(0.01));
  ASSERT_GE(swapped_seen.size(), 2u);
  EXPECT_EQ(swapped_seen[0].topic, "b/out");
  EXPECT_EQ(swapped_seen[1].topic, "a/out");
}

TEST(CoreRuntime, DeliversAtTAvail) {
  const auto seen = run_observed(
      "nodes:\n"
      "  sig: {kind: basic.signal, params: {rate: 1000}}\n"
      "  d: {kind: basic.delay, params: {delay: 0.0025}, inputs: {in: sig/out}}\n",
      fast(0.05));
  Time last = 0;
  for (const auto& s : seen) {
    EXPECT_EQ(s.now, s.t_avail) << s.topic << " delivered at " << format_time(s.now);
    EXPECT_GE(s.t_avail, last);
    last = s.t_avail;
  }
  const auto delayed = only(seen, "d/out");
  ASSERT_EQ(delayed.size(), 48u);  // t = 0 .. 47.5 ms reach their t_avail by 50 ms
  for (const auto& s : delayed) {
    EXPECT_EQ(s.t_avail, s.t + 2'500'000);  // `t` stays the capture time
  }
  // The copy of t = 0 arrives after the originals of 1 and 2 ms, before that of 3 ms.
  std::vector<std::string> order;
  for (const auto& s : seen) order.push_back(s.topic + "@" + format_time(s.t));
  const auto pos = [&](const std::string& key) { return std::find(order.begin(), order.end(), key) - order.begin(); };
  EXPECT_LT(pos("sig/out@0.002000000"), pos("d/out@0.000000000"));
  EXPECT_LT(pos("d/out@0.000000000"), pos("sig/out@0.003000000"));
}

TEST(CoreRuntime, DropOldestQueueKeepsTheNewestAndCountsDrops) {
  // 10 messages published at once into a queue of 4: the 6 oldest are dropped, values 6..9 arrive.
  RunResult r;
  run_observed(
      "nodes:\n"
      "  src: {kind: coretest.pattern, params: {count: 1, burst: 10}}\n"
      "  probe:\n"
      "    kind: basic.probe\n"
      "    params: {min: 6, min_count: 4, max_count: 4}\n"
      "    inputs: {in: {from: src/out, queue: {size: 4, policy: drop_oldest}}}\n"
      "  all: {kind: basic.probe, params: {min_count: 10, max_count: 10}, inputs: {in: src/out}}\n",
      fast(1), &r);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(stats_of(r, "src").out, 10u);
  EXPECT_EQ(stats_of(r, "probe").in, 4u);
  EXPECT_EQ(stats_of(r, "probe").dropped, 6u);
  EXPECT_EQ(stats_of(r, "all").in, 10u);  // the other subscriber has its own queue (block)
  EXPECT_EQ(stats_of(r, "all").dropped, 0u);

  // Bursts at three different times: each drops its own oldest six.
  run_observed(
      "nodes:\n"
      "  src: {kind: coretest.pattern, params: {count: 3, burst: 10, period: 0.01}}\n"
      "  probe:\n"
      "    kind: basic.probe\n"
      "    params: {min_count: 12, max_count: 12}\n"
      "    inputs: {in: {from: src/out, queue: {size: 4, policy: drop_oldest}}}\n",
      fast(1), &r);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(stats_of(r, "probe").in, 12u);
  EXPECT_EQ(stats_of(r, "probe").dropped, 18u);

  // `block` keeps everything.
  run_observed(
      "nodes:\n"
      "  src: {kind: coretest.pattern, params: {count: 1, burst: 10}}\n"
      "  probe:\n"
      "    kind: basic.probe\n"
      "    inputs: {in: {from: src/out, queue: {size: 4, policy: block}}}\n",
      fast(1), &r);
  EXPECT_EQ(stats_of(r, "probe").in, 10u);
  EXPECT_EQ(stats_of(r, "probe").dropped, 0u);
}

TEST(CoreRuntime, NonFiniteValuesAreRejectedAndCounted) {
  // Values 0..19; the 3rd, 6th, ... are NaN and the 5th, 10th, ... +inf: 9 of 20 are not finite.
  RunResult r;
  const auto seen = run_observed(
      "nodes:\n"
      "  src: {kind: coretest.pattern, params: {count: 20, nan_every: 3, inf_every: 5}}\n"
      "  probe: {kind: basic.probe, inputs: {in: src/out}}\n",
      fast(1), &r);
  const auto out = only(seen, "src/out");
  ASSERT_EQ(out.size(), 11u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(std::isfinite(value(out[i])));
    EXPECT_EQ(out[i].seq, i);  // rejected messages take no sequence number
  }
  EXPECT_EQ(value(out[2]), 3.0);  // value 2 (the 3rd) was NaN
  EXPECT_EQ(stats_of(r, "src").out, 11u);
  EXPECT_EQ(stats_of(r, "src").rejected_nonfinite, 9u);
  EXPECT_EQ(stats_of(r, "src").dropped, 9u);
  EXPECT_EQ(stats_of(r, "probe").in, 11u);
  EXPECT_EQ(stats_of(r, "probe").rejected_nonfinite, 0u);
}

TEST(CoreRuntime, ThrowingNodeStopsTheRunNamingIt) {
  RunResult r;
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal, params: {rate: 1000}}\n"
                   "  probe: {kind: basic.probe, params: {throw_at: 5}, inputs: {in: sig/out}}\n"),
             fast(1));
  std::vector<Seen> seen;
  attach(rt, seen);
  r = rt.run();
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.interrupted);
  EXPECT_THAT(r.error, HasSubstr("node 'probe' (basic.probe) failed at t=0.004000000"));
  EXPECT_THAT(r.error, HasSubstr("throw_at reached at message 5"));
  EXPECT_EQ(stats_of(r, "probe").errors, 1u);
  EXPECT_EQ(stats_of(r, "probe").in, 5u);
  EXPECT_LE(stats_of(r, "sig").out, 6u);  // it stopped there
  EXPECT_LT(r.sim_end, seconds_to_time(0.01));
  const auto events = only(seen, kEventsTopic);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].text, r.error);
}

TEST(CoreRuntime, OnErrorSkipCountsAndContinues) {
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal, params: {rate: 1000}}\n"
                   "  probe:\n"
                   "    kind: basic.probe\n"
                   "    params: {throw_at: 5}\n"
                   "    inputs: {in: sig/out}\n"
                   "    on_error: skip\n"),
             fast(1));
  std::vector<Seen> seen;
  attach(rt, seen);
  const RunResult r = rt.run();
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.error, "");
  EXPECT_EQ(stats_of(r, "probe").errors, 1u);
  EXPECT_EQ(stats_of(r, "probe").in, 1001u);
  EXPECT_EQ(stats_of(r, "sig").out, 1001u);
  EXPECT_EQ(r.sim_end, kNanosPerSecond);
  const auto events = only(seen, kEventsTopic);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_THAT(events[0].text, HasSubstr("node 'probe' (basic.probe) failed at t=0.004000000"));
  EXPECT_THAT(events[0].text, HasSubstr("(skipped)"));
}

TEST(CoreRuntime, FailureInFinishFailsTheRun) {
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal, params: {rate: 10}}\n"
                   "  probe: {kind: basic.probe, params: {min_count: 100}, inputs: {in: sig/out}}\n"),
             fast(1));
  const RunResult r = rt.run();
  EXPECT_FALSE(r.ok);
  EXPECT_THAT(r.error, HasSubstr("node 'probe' failed in finish: "));
  EXPECT_THAT(r.error, HasSubstr("received 11 messages, expected at least 100"));
}

// 1 s of a constant 1 at 100 Hz through a gain: the output is the gain in force.
const char* kConstantThroughGain =
    "nodes:\n"
    "  sig: {kind: basic.signal, params: {shape: constant, amplitude: 1, rate: 100}}\n"
    "  gain: {kind: basic.gain, inputs: {in: sig/out}}\n";

// Read-your-writes: once set_parameter has accepted a value, parameters() returns it, even
// before the node has it (here: before the run starts, so nothing is applied yet); two
// writes in a row read back as the second, and the node gets the last one.
TEST(CoreRuntime, AcceptedParameterReadsBackBeforeTheNodeHasIt) {
  Runtime rt(build(kConstantThroughGain), fast(1));
  std::vector<Seen> seen;
  attach(rt, seen);
  ASSERT_EQ(rt.set_parameter("gain", "gain", 3.0), std::nullopt);
  EXPECT_EQ(rt.parameters("gain").at("gain"), ParamValue{3.0});
  ASSERT_EQ(rt.set_parameter("gain", "gain", 4.0), std::nullopt);
  EXPECT_EQ(rt.parameters("gain").at("gain"), ParamValue{4.0});
  EXPECT_NE(rt.set_parameter("gain", "gain", std::string("x")), std::nullopt);  // refused: unchanged
  EXPECT_EQ(rt.parameters("gain").at("gain"), ParamValue{4.0});
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(rt.parameters("gain").at("gain"), ParamValue{4.0});
  const auto out = only(seen, "gain/out");
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(value(out.back()), 4.0);
  // Once the run is over nothing can be applied: a write is refused, the value stays.
  EXPECT_EQ(rt.set_parameter("gain", "gain", 5.0).value_or(""), "parameter 'gain.gain' cannot change: the run has ended");
  EXPECT_EQ(rt.parameters("gain").at("gain"), ParamValue{4.0});
}

// A runtime change is checked against its struct's rule with the other values as they
// stand (accepted changes included); a refused one changes nothing.
TEST(CoreRuntime, AChangeThatBreaksItsStructsRuleIsRefused) {
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal, params: {shape: constant, amplitude: 5, rate: 100}}\n"
                   "  band: {kind: coretest.band, inputs: {in: sig/out}, params: {low: 0, high: 1}}\n"),
             fast(1));
  EXPECT_EQ(rt.set_parameter("band", "low", 1.0).value_or(""),
            "parameter 'band.low' cannot be 1: high must be above low");
  ASSERT_EQ(rt.set_parameter("band", "high", 3.0), std::nullopt);
  ASSERT_EQ(rt.set_parameter("band", "low", 2.0), std::nullopt);  // valid with the accepted high
  EXPECT_NE(rt.set_parameter("band", "high", 2.0), std::nullopt);
  EXPECT_EQ(rt.parameters("band").at("high"), ParamValue{3.0});
  std::vector<Seen> seen;
  attach(rt, seen);
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  const auto out = only(seen, "band/out");
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(value(out.back()), 3.0);  // 5 clipped to the band [2, 3] the node got
}

// Parameter observers hear each applied change as data (node, name, old, new, time),
// before its event is published.
TEST(CoreRuntime, ParameterObserversHearEachAppliedChange) {
  Runtime rt(build(kConstantThroughGain), fast(1));
  std::vector<ParameterChange> changes;
  std::vector<bool> event_before_change;
  std::vector<Seen> seen;
  attach(rt, seen);
  rt.add_parameter_observer([&](const ParameterChange& c) {
    changes.push_back(c);
    bool announced = false;
    for (const auto& e : only(seen, "runtime/events")) announced = announced || e.text.starts_with("param gain.gain");
    event_before_change.push_back(announced);
  });
  bool asked = false;
  rt.add_observer([&](int, const Topic& topic, const Message& m) {
    if (topic.name != "gain/out" || asked || m.t < seconds_to_time(0.5)) return;
    asked = true;
    EXPECT_EQ(rt.set_parameter("gain", "gain", 2.5), std::nullopt);
  });
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0].node, "gain");
  EXPECT_EQ(changes[0].param, "gain");
  EXPECT_EQ(changes[0].old_value, ParamValue{1.0});
  EXPECT_EQ(changes[0].new_value, ParamValue{2.5});
  EXPECT_GE(changes[0].t, seconds_to_time(0.5));
  EXPECT_FALSE(event_before_change[0]);  // heard before the event "param gain.gain = 2.5 (was 1)"
  bool announced = false;
  for (const auto& e : only(seen, "runtime/events")) announced = announced || e.text == "param gain.gain = 2.5 (was 1)";
  EXPECT_TRUE(announced);
}

// A change accepted in the last moments of a run, which the loop ends before applying,
// does not stay in the snapshot: after the run it shows what the node really had.
TEST(CoreRuntime, AChangeTheRunEndsBeforeApplyingIsNotReadBack) {
  Runtime rt(build(kConstantThroughGain), fast(1));
  std::vector<Seen> seen;
  attach(rt, seen);
  bool asked = false;
  rt.add_observer([&](int, const Topic& topic, const Message& m) {
    if (topic.name != "gain/out" || asked || m.t < seconds_to_time(1.0)) return;
    asked = true;
    EXPECT_EQ(rt.set_parameter("gain", "gain", 9.0), std::nullopt);  // the last output of the run
  });
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_TRUE(asked);
  bool applied = false;
  for (const auto& e : only(seen, kEventsTopic)) applied = applied || e.text.starts_with("param gain.gain = 9");
  ASSERT_FALSE(applied) << "the scenario: nothing is left to deliver after the last output, so the loop ends first";
  EXPECT_EQ(rt.parameters("gain").at("gain"), ParamValue{1.0});
}

TEST(CoreRuntime, SetParameterFromAnotherThreadWhileRunningRealtime) {
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal, params: {shape: constant, amplitude: 1, rate: 200}}\n"
                   "  gain: {kind: basic.gain, inputs: {in: sig/out}}\n"),
             realtime(30));  // stopped below once the change has shown
  std::vector<Seen> seen;
  attach(rt, seen);
  std::atomic<bool> changed_output{false};
  rt.add_observer([&](int, const Topic& topic, const Message& m) {
    if (topic.name == "gain/out" && m.as<Scalar>().value == 5.0) changed_output = true;
  });
  EXPECT_EQ(rt.parameters("gain").at("gain"), ParamValue{1.0});
  EXPECT_TRUE(rt.parameters("ghost").empty());

  RunResult result;
  std::thread runner([&] { result = rt.run(); });
  const bool started = eventually([&] { return rt.now() >= seconds_to_time(0.1); });
  std::vector<std::optional<std::string>> replies;
  if (started) {
    replies.push_back(rt.set_parameter("gain", "gain", 3.0));
    replies.push_back(rt.set_parameter("gain", "offset", std::int64_t{2}));  // widened
    replies.push_back(rt.set_parameter("sig", "frequency", -1.0));           // out of range
    replies.push_back(rt.set_parameter("sig", "shape", std::string("sine")));  // not runtime
    replies.push_back(rt.set_parameter("gain", "gain", std::string("x")));   // wrong type
    replies.push_back(rt.set_parameter("gain", "gain", std::nan("")));       // not finite
    replies.push_back(rt.set_parameter("ghost", "gain", 1.0));
    replies.push_back(rt.set_parameter("gain", "nope", 1.0));
    const auto counters = rt.stats();  // readable while running
    EXPECT_EQ(counters.size(), 2u);
    EXPECT_TRUE(eventually([&] { return rt.parameters("gain").at("offset") == ParamValue{2.0}; }));
    EXPECT_TRUE(eventually([&] { return changed_output.load(); }));
  }
  rt.request_stop();
  runner.join();
  ASSERT_TRUE(started) << "the run did not reach 0.1 s";
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_TRUE(result.interrupted);

  ASSERT_EQ(replies.size(), 8u);
  EXPECT_EQ(replies[0], std::nullopt);
  EXPECT_EQ(replies[1], std::nullopt);
  EXPECT_EQ(replies[2].value_or(""), "parameter 'sig.frequency' must be at least 0, got -1");
  EXPECT_EQ(replies[3].value_or(""), "parameter 'sig.shape' cannot change while running");
  EXPECT_EQ(replies[4].value_or(""), "parameter 'gain.gain' expects double, got 'x'");
  EXPECT_THAT(replies[5].value_or(""), HasSubstr("finite"));
  EXPECT_EQ(replies[6].value_or(""), "no node 'ghost'");
  EXPECT_EQ(replies[7].value_or(""), "node 'gain' has no parameter 'nope'");

  // Applied, and only the valid ones.
  const auto gain_params = rt.parameters("gain");
  EXPECT_EQ(gain_params.at("gain"), ParamValue{3.0});
  ASSERT_TRUE(std::holds_alternative<double>(gain_params.at("offset")));
  EXPECT_EQ(gain_params.at("offset"), ParamValue{2.0});
  EXPECT_EQ(rt.parameters("sig").at("frequency"), ParamValue{1.0});
  EXPECT_EQ(rt.parameters("sig").at("shape"), ParamValue{std::string("constant")});

  // Announced on runtime/events.
  std::vector<std::string> events;
  for (const auto& s : only(seen, kEventsTopic)) events.push_back(s.text);
  EXPECT_EQ(events, (std::vector<std::string>{"param gain.gain = 3 (was 1)", "param gain.offset = 2 (was 0)"}));

  // Took effect: 1 * 1 + 0 before, 3 * 1 + 2 after, never back.
  const auto out = only(seen, "gain/out");
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(value(out.front()), 1.0);
  EXPECT_EQ(value(out.back()), 5.0);
  double last = 0;
  for (const auto& s : out) {
    const double v = value(s);
    EXPECT_TRUE(v == 1.0 || v == 3.0 || v == 5.0) << v;
    EXPECT_GE(v, last);
    last = v;
  }
}

TEST(CoreRuntime, RequestStopFromAnotherThread) {
  Runtime rt(build("nodes:\n  sig: {kind: basic.signal, params: {rate: 100}}\n"), realtime(30));
  RunResult result;
  std::thread runner([&] { result = rt.run(); });
  const bool started = eventually([&] { return rt.now() >= seconds_to_time(0.05); });
  rt.request_stop();
  runner.join();
  ASSERT_TRUE(started);
  EXPECT_TRUE(result.interrupted);
  EXPECT_TRUE(result.ok) << result.error;
  EXPECT_LT(result.sim_end, seconds_to_time(25));
  EXPECT_LT(result.wall_s, 25.0);

  // A stop requested before the run starts ends it at once.
  Runtime early(build("nodes:\n  sig: {kind: basic.signal, params: {rate: 100}}\n"), realtime(30));
  early.request_stop();
  const RunResult r = early.run();
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(stats_of(r, "sig").out, 0u);
}

TEST(CoreRuntime, RealtimePacesToTheWallClock) {
  const std::string yaml =
      "nodes:\n"
      "  sig: {kind: basic.signal, params: {rate: 100}}\n"
      "  gain: {kind: basic.gain, inputs: {in: sig/out}}\n";
  {
    Runtime rt(build(yaml), realtime(0.3));
    const RunResult r = rt.run();
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.sim_end, seconds_to_time(0.3));
    EXPECT_GE(r.wall_s, 0.3 - 1e-3);  // the last sample (t = 0.3 s) waited for its time
    EXPECT_EQ(stats_of(r, "gain").in, 31u);
    EXPECT_GE(r.max_lateness_s, 0.0);
    EXPECT_LE(r.mean_lateness_s, r.max_lateness_s);
  }
  {
    RunOptions twice = realtime(0.4);
    twice.realtime_speed = 2.0;  // 2 simulated seconds per wall second
    Runtime rt(build(yaml), twice);
    const RunResult r = rt.run();
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_GE(r.wall_s, 0.2 - 1e-3);
  }
  {
    // Fast mode does not wait: 30 simulated seconds in well under that.
    Runtime rt(build(yaml), fast(30));
    const RunResult r = rt.run();
    EXPECT_LT(r.wall_s, 20.0);
    EXPECT_EQ(r.max_lateness_s, 0.0);
  }
}

TEST(CoreRuntime, RealtimeReportsLatenessWhenNodesAreTooSlow) {
  // 201 messages at 2 ms of work each take >= 0.4 s for 0.2 s of simulated time: the last
  // deliveries are at least 0.2 s late.
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal, params: {rate: 1000}}\n"
                   "  busy: {kind: coretest.busy, params: {spin_us: 2000}, inputs: {in: sig/out}}\n"),
             realtime(0.2));
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(stats_of(r, "busy").in, 201u);
  EXPECT_GE(r.wall_s, 0.4);
  EXPECT_GE(r.max_lateness_s, 0.19);
  EXPECT_GT(r.mean_lateness_s, 0.0);
  EXPECT_GE(stats_of(r, "busy").mean_ns, 1.9e6);
  EXPECT_GE(stats_of(r, "busy").p99_ns, 1.9e6);
}

TEST(CoreRuntime, PerNodeCountersAndTiming) {
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal, params: {rate: 1000}}\n"
                   "  gain: {kind: basic.gain, inputs: {in: sig/out}}\n"
                   "  probe: {kind: basic.probe, inputs: {in: gain/out}}\n"),
             fast(1));
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.sim_end, kNanosPerSecond);
  ASSERT_EQ(r.nodes.size(), 3u);
  const auto& sig = stats_of(r, "sig");
  const auto& gain = stats_of(r, "gain");
  const auto& probe = stats_of(r, "probe");
  EXPECT_EQ(sig.kind, "basic.signal");
  EXPECT_EQ(gain.kind, "basic.gain");
  EXPECT_EQ(sig.in, 0u);
  EXPECT_EQ(sig.out, 1001u);  // t = 0, 1 ms, ..., 1 s
  EXPECT_EQ(sig.wakeups, 1001u);
  EXPECT_EQ(gain.in, 1001u);
  EXPECT_EQ(gain.out, 1001u);
  EXPECT_EQ(gain.wakeups, 0u);
  EXPECT_EQ(probe.in, 1001u);
  EXPECT_EQ(probe.out, 0u);
  for (const auto& s : r.nodes) {
    EXPECT_EQ(s.dropped, 0u) << s.name;
    EXPECT_EQ(s.errors, 0u) << s.name;
    EXPECT_GT(s.mean_ns, 0.0) << s.name;
    EXPECT_GT(s.p99_ns, 0.0) << s.name;
  }
  // The thread-safe snapshot agrees with the result.
  const auto later = rt.stats();
  ASSERT_EQ(later.size(), r.nodes.size());
  for (std::size_t i = 0; i < later.size(); ++i) {
    EXPECT_EQ(later[i].name, r.nodes[i].name);
    EXPECT_EQ(later[i].in, r.nodes[i].in);
    EXPECT_EQ(later[i].out, r.nodes[i].out);
  }
  EXPECT_EQ(rt.now(), kNanosPerSecond);
  EXPECT_TRUE(r.metrics.empty());  // no eval nodes
}

TEST(CoreRuntime, ProgressIsReportedWithTheEnd) {
  RunOptions options = fast(2);
  std::vector<std::pair<Time, Time>> calls;
  options.progress = [&](Time now, Time end) { calls.emplace_back(now, end); };
  Runtime rt(build("nodes:\n  sig: {kind: basic.signal, params: {rate: 1000}}\n"), options);
  ASSERT_TRUE(rt.run().ok);
  ASSERT_FALSE(calls.empty());
  EXPECT_EQ(calls.back(), std::make_pair(seconds_to_time(2), seconds_to_time(2)));
  for (const auto& [now, end] : calls) {
    EXPECT_LE(now, end);
    EXPECT_EQ(end, seconds_to_time(2));
  }
}

TEST(CoreRuntime, WarningsArePublishedCountedAndLoggedOncePerText) {
  RunOptions options = fast(1);
  std::vector<std::string> log;
  options.log_warning = [&](const std::string& line) { log.push_back(line); };
  Runtime rt(build("nodes:\n"
                   "  w: {kind: coretest.warner, params: {count: 3, at_finish: 'never saw the LED'}}\n"
                   "  quiet: {kind: coretest.warner, params: {count: 0}}\n"),
             options);
  std::vector<Seen> seen;
  attach(rt, seen);
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;

  // Every warning is an event attributed to the node, as event() makes it (not the one
  // from finish(), as events are not published there).
  std::vector<std::string> events;
  for (const auto& e : only(seen, kEventsTopic)) events.push_back(e.text);
  EXPECT_THAT(events, ::testing::ElementsAre("w: input ignored: voltage below zero", "w: rest column not learned",
                                             "w: input ignored: voltage below zero",
                                             "w: input ignored: voltage below zero"));

  // The console has each text once as it first comes, then the repeat count at the end.
  EXPECT_THAT(log, ::testing::ElementsAre("w: input ignored: voltage below zero", "w: rest column not learned",
                                          "w: never saw the LED",
                                          "w: input ignored: voltage below zero (repeated 2 more times, 3 in all)"));

  // Counted per node, in the result and in the summary.
  EXPECT_EQ(stats_of(r, "w").warnings, 5u);
  EXPECT_EQ(stats_of(r, "quiet").warnings, 0u);
  EXPECT_EQ(r.warnings, 5u);
  ASSERT_EQ(r.warning_texts.size(), 3u);
  EXPECT_EQ(r.warning_texts[0].node, "w");
  EXPECT_EQ(r.warning_texts[0].text, "input ignored: voltage below zero");
  EXPECT_EQ(r.warning_texts[0].count, 3u);
  EXPECT_EQ(r.warning_texts[1].text, "rest column not learned");
  EXPECT_EQ(r.warning_texts[1].count, 1u);
  EXPECT_EQ(r.warning_texts[2].text, "never saw the LED");
  const auto j = run_summary_json(rt.graph(), r);
  EXPECT_EQ(j.at("nodes").at("w").at("warnings"), 5);
  EXPECT_EQ(j.at("nodes").at("quiet").at("warnings"), 0);
  EXPECT_EQ(j.at("warnings"), 5);
  // The thread-safe snapshot (what the monitor reads) has the counter too.
  EXPECT_EQ(rt.stats()[static_cast<std::size_t>(rt.graph().find_node("w"))].warnings, 5u);
}

TEST(CoreRuntime, SkippedFaultsGoToTheLogOncePerCause) {
  RunOptions options = fast(1);
  std::vector<std::string> log;
  options.log_warning = [&](const std::string& line) { log.push_back(line); };
  // Every one of the 101 messages (100 Hz, 0 to 1 s) is above the probe's max: the same fault.
  Runtime rt(build("nodes:\n"
                   "  sig: {kind: basic.signal, params: {shape: constant, amplitude: 1, rate: 100}}\n"
                   "  probe: {kind: basic.probe, params: {max: 0.5}, inputs: {in: sig/out}, on_error: skip}\n"),
             options);
  std::vector<Seen> seen;
  attach(rt, seen);
  const RunResult r = rt.run();
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(only(seen, kEventsTopic).size(), 101u);  // the events keep every fault, with its time
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[0], "node 'probe' (basic.probe) failed at t=0.000000000: probe: value 1 is above max 0.5 (skipped)");
  EXPECT_EQ(log[1], "node 'probe' (basic.probe) failed again: probe: value 1 is above max 0.5 (skipped; 100 more "
                    "times, 101 in all)");
  EXPECT_EQ(stats_of(r, "probe").errors, 101u);
  EXPECT_EQ(r.skipped_faults, 101u);
  EXPECT_EQ(r.warnings, 0u);
  EXPECT_EQ(run_summary_json(rt.graph(), r).at("skipped_faults"), 101);
}
