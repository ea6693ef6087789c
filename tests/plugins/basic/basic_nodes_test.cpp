// The basic plugin's nodes, each run in a small pipeline on the fast clock and observed
// message by message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "harness.hpp"

namespace {

using namespace tipcast;
using tipcast_test::capture_times;
using tipcast_test::delivery_times;
using tipcast_test::ns;
using tipcast_test::Observed;
using tipcast_test::run_pipeline;
using tipcast_test::scalar_values;
using ::testing::HasSubstr;

std::string signal_pipeline(const std::string& params, double duration = 1.0) {
  return "duration: " + std::to_string(duration) + "\nnodes:\n  sig: {kind: basic.signal, params: {" + params + "}}\n";
}

bool contains(const std::vector<std::string>& lines, const std::string& part) {
  for (const auto& l : lines) {
    if (l.find(part) != std::string::npos) return true;
  }
  return false;
}

// --- basic.signal --------------------------------------------------------------------

TEST(BasicSignal, ConstantIsOffsetPlusAmplitudeAtEveryRateStep) {
  const Observed o = run_pipeline(signal_pipeline("shape: constant, amplitude: 2, offset: 0.5, rate: 100"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& out = o.topic("sig/out");
  // Samples at k / rate for k = 0 .. 100: both ends of the 1 s run are included.
  ASSERT_EQ(out.size(), 101u);
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].t, static_cast<Time>(k) * 10'000'000) << k;
    EXPECT_EQ(out[k].t_avail, out[k].t) << k;
    EXPECT_EQ(out[k].as<Scalar>().value, 2.5) << k;
  }
  EXPECT_EQ(o.node("sig").out, 101u);
}

TEST(BasicSignal, StepSwitchesAtStepTimeInclusive) {
  const Observed o = run_pipeline(signal_pipeline("shape: step, amplitude: 3, offset: -1, step_time: 0.5, rate: 100"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& out = o.topic("sig/out");
  ASSERT_EQ(out.size(), 101u);
  for (const auto& m : out) EXPECT_EQ(m.as<Scalar>().value, m.t < ns(0.5) ? -1.0 : 2.0) << format_time(m.t);
  EXPECT_EQ(out[49].as<Scalar>().value, -1.0);
  EXPECT_EQ(out[50].t, ns(0.5));
  EXPECT_EQ(out[50].as<Scalar>().value, 2.0);

  // With step_duration the step is a pulse: on from step_time for that long, then back.
  const Observed pulse = run_pipeline(
      signal_pipeline("shape: step, amplitude: 3, offset: -1, step_time: 0.5, step_duration: 0.2, rate: 100"));
  ASSERT_TRUE(pulse.result.ok) << pulse.result.error;
  for (const auto& m : pulse.topic("sig/out")) {
    EXPECT_EQ(m.as<Scalar>().value, m.t >= ns(0.5) && m.t < ns(0.7) ? 2.0 : -1.0) << format_time(m.t);
  }
}

TEST(BasicSignal, SineFollowsAmplitudeFrequencyPhaseAndOffset) {
  const Observed o =
      run_pipeline(signal_pipeline("shape: sine, amplitude: 1.5, offset: 0.1, frequency: 2, phase: 0.3, rate: 1000"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& out = o.topic("sig/out");
  ASSERT_EQ(out.size(), 1001u);
  const double two_pi = 2 * std::numbers::pi;
  for (const auto& m : out) {
    const double s = time_to_seconds(m.t);
    EXPECT_NEAR(m.as<Scalar>().value, 0.1 + 1.5 * std::sin(two_pi * 2 * s + 0.3), 1e-12) << s;
  }
  EXPECT_NEAR(out[0].as<Scalar>().value, 0.1 + 1.5 * std::sin(0.3), 1e-15);
  // A quarter period later (t = 0.125 s) the phase has advanced by pi/2.
  EXPECT_NEAR(out[125].as<Scalar>().value, 0.1 + 1.5 * std::cos(0.3), 1e-12);
  double lo = 1e9, hi = -1e9;
  for (double v : scalar_values(out)) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_NEAR(hi, 1.6, 1e-5);
  EXPECT_NEAR(lo, -1.4, 1e-5);
}

int sign_changes(const std::vector<Message>& out, Time from, Time to) {
  int changes = 0;
  double last = 0;
  for (const auto& m : out) {
    if (m.t < from || m.t > to) continue;
    const double v = m.as<Scalar>().value;
    if (v == 0) continue;
    if (last != 0 && (v > 0) != (last > 0)) ++changes;
    last = v;
  }
  return changes;
}

TEST(BasicSignal, ChirpSweepsLinearlyFromFrequencyToFrequencyEndOverTheRun) {
  // 1 Hz -> 11 Hz over the 2 s run: phase/(2 pi) = t + 2.5 t^2, 12 cycles in all.
  const Observed o = run_pipeline(
      signal_pipeline("shape: chirp, amplitude: 2, frequency: 1, frequency_end: 11, rate: 10000", 2.0));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& out = o.topic("sig/out");
  ASSERT_EQ(out.size(), 20001u);
  for (std::size_t k = 0; k < out.size(); k += 997) {
    const double s = time_to_seconds(out[k].t);
    EXPECT_NEAR(out[k].as<Scalar>().value, 2 * std::sin(2 * std::numbers::pi * (s + 2.5 * s * s)), 1e-9) << s;
  }
  const int total = sign_changes(out, 0, ns(2.0));
  EXPECT_GE(total, 23);  // 24 half-cycles; the last one ends exactly at t = 2 s
  EXPECT_LE(total, 24);
  // 1.125 cycles in the first half second, 4.875 in the last.
  EXPECT_EQ(sign_changes(out, 0, ns(0.5)), 2);
  EXPECT_GE(sign_changes(out, ns(1.5), ns(2.0)), 9);
}

TEST(BasicSignal, NoiseIsReproducibleBySeedAndDiffersAcrossSeedsAndNodes) {
  const auto pipeline = [](int seed) {
    return "duration: 2\nseed: " + std::to_string(seed) +
           "\nnodes:\n"
           "  a: {kind: basic.signal, params: {shape: noise, amplitude: 0.5, offset: 3, rate: 10000}}\n"
           "  b: {kind: basic.signal, params: {shape: noise, amplitude: 0.5, offset: 3, rate: 10000}}\n";
  };
  const Observed first = run_pipeline(pipeline(1));
  const Observed again = run_pipeline(pipeline(1));
  const Observed other = run_pipeline(pipeline(2));
  ASSERT_TRUE(first.result.ok && again.result.ok && other.result.ok);
  const auto a1 = scalar_values(first.topic("a/out"));
  ASSERT_EQ(a1.size(), 20001u);
  EXPECT_EQ(a1, scalar_values(again.topic("a/out")));
  EXPECT_EQ(scalar_values(first.topic("b/out")), scalar_values(again.topic("b/out")));
  EXPECT_NE(a1, scalar_values(other.topic("a/out")));
  EXPECT_NE(a1, scalar_values(first.topic("b/out")));  // each node has its own seed

  // N(offset, amplitude^2): 20001 samples put the mean within 0.0035 (1 sigma) of 3.
  double sum = 0, sum_sq = 0;
  for (double v : a1) sum += v;
  const double mean = sum / static_cast<double>(a1.size());
  for (double v : a1) sum_sq += (v - mean) * (v - mean);
  const double sd = std::sqrt(sum_sq / static_cast<double>(a1.size() - 1));
  EXPECT_NEAR(mean, 3.0, 0.02);
  EXPECT_NEAR(sd, 0.5, 0.02);
}

TEST(BasicSignal, SampleTimesAreExactNanosecondsOfKOverRate) {
  const Observed o = run_pipeline(signal_pipeline("shape: constant, rate: 3"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(capture_times(o.topic("sig/out")), (std::vector<Time>{0, 333'333'333, 666'666'667, 1'000'000'000}));

  // No rounding accumulates over many samples: sample k is round(k * 1e9 / 7000) ns.
  const Observed fine = run_pipeline(signal_pipeline("shape: constant, rate: 7000"));
  const auto times = capture_times(fine.topic("sig/out"));
  ASSERT_EQ(times.size(), 7001u);
  for (std::size_t k = 0; k < times.size(); ++k) {
    EXPECT_EQ(times[k], std::llround(static_cast<double>(k) * 1e9 / 7000.0)) << k;
  }
}

TEST(BasicSignal, StartDelaysTheFirstSampleAndStopEndsThem) {
  const Observed o = run_pipeline(signal_pipeline("shape: constant, rate: 10, start: 0.25, stop: 0.5"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(capture_times(o.topic("sig/out")), (std::vector<Time>{ns(0.25), ns(0.35), ns(0.45)}));

  const Observed inclusive = run_pipeline(signal_pipeline("shape: constant, rate: 10, stop: 0.5"));
  EXPECT_EQ(capture_times(inclusive.topic("sig/out")),
            (std::vector<Time>{0, ns(0.1), ns(0.2), ns(0.3), ns(0.4), ns(0.5)}));
}

TEST(BasicSignal, StopBeforeStartMakesNoSample) {
  const Observed o = run_pipeline(signal_pipeline("shape: constant, rate: 10, start: 0.5, stop: 0.2"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_TRUE(o.topic("sig/out").empty());
}

TEST(BasicSignal, UnknownShapeIsAConfigurationError) {
  const std::string errors = tipcast_test::build_errors(signal_pipeline("shape: square"));
  EXPECT_THAT(errors, HasSubstr("test.yaml:3:"));
  EXPECT_THAT(errors, HasSubstr("sig.shape"));
}

// --- basic.gain ----------------------------------------------------------------------

const char* kGainPipeline = R"(duration: 1
nodes:
  sig: {kind: basic.signal, params: {shape: constant, amplitude: 1.5, rate: 100}}
  g:   {kind: basic.gain, params: {gain: 2, offset: 0.5}, inputs: {in: sig/out}}
)";

TEST(BasicGain, AppliesGainThenOffsetAndKeepsTimes) {
  const Observed o = run_pipeline(kGainPipeline);
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& in = o.topic("sig/out");
  const auto& out = o.topic("g/out");
  ASSERT_EQ(out.size(), 101u);
  EXPECT_EQ(capture_times(out), capture_times(in));
  EXPECT_EQ(delivery_times(out), delivery_times(in));
  for (double v : scalar_values(out)) EXPECT_EQ(v, 3.5);
  EXPECT_EQ(o.node("g").in, 101u);
  EXPECT_EQ(o.node("g").out, 101u);
}

TEST(BasicGain, RuntimeChangeTakesEffectFromTheNextMessage) {
  bool changed = false;
  std::optional<std::string> refusal_rate, refusal_range;
  const Observed o = run_pipeline(kGainPipeline, [&](Runtime& rt, const Topic& topic, const Message& m) {
    if (changed || topic.name != "g/out" || m.t < ns(0.5)) return;
    changed = true;
    EXPECT_EQ(rt.set_parameter("g", "gain", ParamValue{3.0}), std::nullopt);
    EXPECT_EQ(rt.set_parameter("g", "offset", ParamValue{std::int64_t{-2}}), std::nullopt);  // integers widen
    refusal_rate = rt.set_parameter("sig", "rate", ParamValue{50.0});
    refusal_range = rt.set_parameter("sig", "frequency", ParamValue{-1.0});
  });
  ASSERT_TRUE(o.result.ok) << o.result.error;
  for (const auto& m : o.topic("g/out")) {
    EXPECT_EQ(m.as<Scalar>().value, m.t <= ns(0.5) ? 3.5 : 3.0 * 1.5 - 2.0) << format_time(m.t);
  }
  EXPECT_TRUE(contains(o.events, "param g.gain = 3 (was 2)"));
  EXPECT_TRUE(contains(o.events, "param g.offset = -2 (was 0.5)"));
  ASSERT_TRUE(refusal_rate.has_value());
  EXPECT_THAT(*refusal_rate, HasSubstr("cannot change while running"));
  ASSERT_TRUE(refusal_range.has_value());
  EXPECT_THAT(*refusal_range, HasSubstr("sig.frequency"));
}

// --- basic.delay ---------------------------------------------------------------------

TEST(BasicDelay, DelaysDeliveryButKeepsCaptureTime) {
  const Observed o = run_pipeline(R"(duration: 1
nodes:
  sig: {kind: basic.signal, params: {shape: sine, rate: 100}}
  d:   {kind: basic.delay, params: {delay: 0.1}, inputs: {in: sig/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& in = o.topic("sig/out");
  const auto& out = o.topic("d/out");
  // Samples after 0.9 s would arrive after the end of the run.
  ASSERT_EQ(out.size(), 91u);
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].t, in[k].t);
    EXPECT_EQ(out[k].t_avail, in[k].t_avail + ns(0.1));
    EXPECT_EQ(out[k].as<Scalar>().value, in[k].as<Scalar>().value);
  }
}

TEST(BasicDelay, RetimeShiftsCaptureTimeToo) {
  const Observed o = run_pipeline(R"(duration: 1
nodes:
  sig: {kind: basic.signal, params: {shape: sine, rate: 100}}
  d:   {kind: basic.delay, params: {delay: 0.05, retime: true}, inputs: {in: sig/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& in = o.topic("sig/out");
  const auto& out = o.topic("d/out");
  ASSERT_EQ(out.size(), 96u);
  for (std::size_t k = 0; k < out.size(); ++k) {
    EXPECT_EQ(out[k].t, in[k].t + ns(0.05));
    EXPECT_EQ(out[k].t_avail, in[k].t_avail + ns(0.05));
  }
}

TEST(BasicDelay, CarriesTheTypeItIsSetTo) {
  const Observed o = run_pipeline(R"(duration: 1
nodes:
  src: {kind: test.sequence, params: {type: estimate, t: [0.1, 0.2], value: [4, 5]}}
  d:   {kind: basic.delay, params: {type: estimate, delay: 0.25}, inputs: {in: src/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& out = o.topic("d/out");
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].type(), MessageType::estimate);
  EXPECT_EQ(out[1].as<Estimate>().value, 5.0);
  EXPECT_EQ(out[1].t_avail, ns(0.45));

  const std::string line3 = "  d:   {kind: basic.delay, params: {type: vector3}, inputs: {in: sig/out}}";
  EXPECT_THAT(tipcast_test::build_errors("nodes:\n  sig: {kind: basic.signal}\n" + line3 + "\n"),
              HasSubstr("test.yaml:3:" + std::to_string(line3.find("sig/out") + 1) +
                        ": error: type mismatch: 'sig/out' is scalar, input 'd/in' takes vector3"));
}

TEST(BasicDelay, IsTheOnlyNodeThatBreaksACycle) {
  EXPECT_EQ(tipcast_test::build_errors(R"(nodes:
  a: {kind: basic.gain, inputs: {in: d/out}}
  d: {kind: basic.delay, inputs: {in: a/out}}
)"),
            "");
  const std::string errors = tipcast_test::build_errors(R"(nodes:
  a: {kind: basic.gain, inputs: {in: b/out}}
  b: {kind: basic.gain, inputs: {in: a/out}}
)");
  EXPECT_THAT(errors, HasSubstr("test.yaml:2:3: error: cycle through nodes a, b is not broken by a delay node"));
}

// --- basic.decimator -----------------------------------------------------------------

TEST(BasicDecimator, KeepsTheFirstMessageThenEveryFactorth) {
  const Observed o = run_pipeline(R"(duration: 0.9
nodes:
  sig: {kind: basic.signal, params: {shape: sine, rate: 10}}
  dec: {kind: basic.decimator, params: {factor: 3}, inputs: {in: sig/out}}
  all: {kind: basic.decimator, params: {factor: 1}, inputs: {in: sig/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& in = o.topic("sig/out");
  ASSERT_EQ(in.size(), 10u);
  const auto& out = o.topic("dec/out");
  EXPECT_EQ(capture_times(out), (std::vector<Time>{0, ns(0.3), ns(0.6), ns(0.9)}));
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].as<Scalar>().value, in[3 * i].as<Scalar>().value);
    EXPECT_EQ(out[i].t_avail, in[3 * i].t_avail);
  }
  EXPECT_EQ(scalar_values(o.topic("all/out")), scalar_values(in));
}

TEST(BasicDecimator, CarriesOtherTypes) {
  const Observed o = run_pipeline(R"(duration: 1
nodes:
  src: {kind: test.sequence, params: {type: vector3, t: [0.1, 0.2, 0.3, 0.4, 0.5], value: [1, 2, 3, 4, 5]}}
  dec: {kind: basic.decimator, params: {type: vector3, factor: 2}, inputs: {in: src/out}}
)");
  ASSERT_TRUE(o.result.ok) << o.result.error;
  const auto& out = o.topic("dec/out");
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].as<Vector3>().z, 15.0);
  EXPECT_THAT(tipcast_test::build_errors(R"(nodes:
  sig: {kind: basic.signal}
  dec: {kind: basic.decimator, params: {factor: 0}, inputs: {in: sig/out}}
)"),
              HasSubstr("dec.factor"));
}

// --- basic.probe ---------------------------------------------------------------------

std::string probe_pipeline(const std::string& probe_params, const std::string& extra = "") {
  return "duration: 1\nnodes:\n"
         "  sig: {kind: basic.signal, params: {shape: sine, rate: 100}}\n"
         "  p:   {kind: basic.probe, params: {" +
         probe_params + "}, inputs: {in: sig/out}" + extra + "}\n";
}

TEST(BasicProbe, CountsWhatItReceivesAndPassesWithinLimits) {
  const Observed o = run_pipeline(probe_pipeline("min_count: 101, max_count: 101, min: -1, max: 1"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  EXPECT_EQ(o.node("p").in, 101u);
  EXPECT_EQ(o.node("p").errors, 0u);
}

TEST(BasicProbe, TooFewOrTooManyMessagesFailTheRunAtTheEnd) {
  const Observed few = run_pipeline(probe_pipeline("min_count: 102"));
  EXPECT_FALSE(few.result.ok);
  EXPECT_EQ(few.result.error, "node 'p' failed in finish: probe: received 101 messages, expected at least 102");
  EXPECT_EQ(few.result.sim_end, ns(1.0));  // the run itself went to the end

  const Observed many = run_pipeline(probe_pipeline("max_count: 100"));
  EXPECT_FALSE(many.result.ok);
  EXPECT_EQ(many.result.error, "node 'p' failed in finish: probe: received 101 messages, expected at most 100");
}

TEST(BasicProbe, ValueOutsideMinMaxStopsTheRunAtThatMessage) {
  // sin(2 pi t) first exceeds 0.5 at the sample t = 0.09 s.
  const Observed o = run_pipeline(probe_pipeline("max: 0.5"));
  EXPECT_FALSE(o.result.ok);
  EXPECT_THAT(o.result.error, HasSubstr("node 'p' (basic.probe) failed at t=0.090000000: probe: value 0.53582679497899"));
  EXPECT_THAT(o.result.error, HasSubstr(" is above max 0.5"));
  EXPECT_EQ(o.result.sim_end, ns(0.09));
  EXPECT_EQ(o.node("p").errors, 1u);

  const Observed low = run_pipeline(probe_pipeline("min: -0.5"));
  EXPECT_FALSE(low.result.ok);
  EXPECT_THAT(low.result.error, HasSubstr("failed at t=0.590000000: probe: value -0.53582679497899"));
  EXPECT_THAT(low.result.error, HasSubstr(" is below min -0.5"));
}

TEST(BasicProbe, OnErrorSkipCountsFailuresAndRunsOn) {
  const Observed o = run_pipeline(probe_pipeline("max: 0.5", ", on_error: skip"));
  ASSERT_TRUE(o.result.ok) << o.result.error;
  // Samples with sin(2 pi t) > 0.5: t = 0.09 .. 0.41 s.
  EXPECT_EQ(o.node("p").errors, 33u);
  EXPECT_TRUE(contains(o.events, "(skipped)"));
}

TEST(BasicProbe, MonotonicCheckCatchesCaptureTimeGoingBack) {
  const std::string src =
      "  src: {kind: test.sequence, params: {t: [0.1, 0.3, 0.2], t_avail: [0.1, 0.3, 0.35], value: [1, 2, 3]}}\n";
  const Observed strict = run_pipeline("duration: 1\nnodes:\n" + src +
                                       "  p: {kind: basic.probe, inputs: {in: src/out}}\n");
  EXPECT_FALSE(strict.result.ok);
  EXPECT_THAT(strict.result.error,
              HasSubstr("failed at t=0.350000000: probe: t went backwards from 0.300000000 to 0.200000000"));

  const Observed lax = run_pipeline("duration: 1\nnodes:\n" + src +
                                    "  p: {kind: basic.probe, params: {monotonic: false, min_count: 3}, inputs: {in: src/out}}\n");
  EXPECT_TRUE(lax.result.ok) << lax.result.error;
}

TEST(BasicProbe, ThrowAtFailsOnTheNthMessage) {
  const Observed o = run_pipeline(probe_pipeline("throw_at: 3"));
  EXPECT_FALSE(o.result.ok);
  EXPECT_THAT(o.result.error, HasSubstr("node 'p' (basic.probe) failed at t=0.020000000: probe: throw_at reached at message 3"));
  EXPECT_EQ(o.node("p").in, 3u);
}

TEST(BasicProbe, AcceptsAnyType) {
  const Observed o = run_pipeline(R"(duration: 1
nodes:
  src: {kind: test.sequence, params: {type: truth, t: [0.1, 0.2], value: [100, 200]}}
  p:   {kind: basic.probe, params: {max: 1, min_count: 2, max_count: 2}, inputs: {in: src/out}}
)");
  EXPECT_TRUE(o.result.ok) << o.result.error;  // min/max only apply to scalars
}

}  // namespace
