// The server's per-topic history (server/src/history.hpp) and the GET /api/history route,
// without a server: bucket contents against a brute-force reference, the ring's bound and
// wrap, late messages, the `seconds` filter, unknown channels, NaN, the events list, the
// document's exact layout, allocation-free add(), one writer and one reader at once, and
// the memory taken for pipelines/default.yaml.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <new>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../../server/src/history.hpp"
#include "../../server/src/http_routes.hpp"
#include "harness.hpp"
#include "tipcast/message_codec.hpp"

// Counts the allocations of the thread that asks (AddAllocatesNothing). GCC 12 takes the
// free() of these replacements for a mismatch wherever a delete is inlined; it is not one.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
thread_local bool g_counting = false;
thread_local std::size_t g_allocations = 0;
}  // namespace
void* operator new(std::size_t size) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using nlohmann::json;
using tipcast::Graph;
using tipcast::Message;
using tipcast::MessageType;
using tipcast::Time;
using tipcast::server::History;
using tipcast_test::ns;

// Topic indices of graph().
enum : int { kEvents, kAccel, kTruth, kCamera, kPrediction, kEncoder, kVoltage, kEstimate };

Graph graph() {
  Graph g;
  const std::pair<const char*, MessageType> topics[] = {
      {"runtime/events", MessageType::event},  {"rig/accel", MessageType::vector3},
      {"rig/truth", MessageType::truth},       {"rig/camera", MessageType::image},
      {"predictor/prediction", MessageType::prediction}, {"rig/encoder", MessageType::count},
      {"rig/voltage", MessageType::scalar},    {"fusion/estimate", MessageType::estimate},
  };
  for (const auto& [name, type] : topics) {
    tipcast::Topic t;
    t.name = name;
    t.type = type;
    g.topics.push_back(std::move(t));
  }
  return g;
}

Message msg(Time t, tipcast::Payload payload) {
  Message m;
  m.t = m.t_avail = t;
  m.payload = std::move(payload);
  return m;
}
Message scalar(double t_s, double v) { return msg(ns(t_s), tipcast::Scalar{v}); }

// The 11 kHz accelerometer's i-th sample: capture time floor(i / 11000 s) in ns.
Time accel_time(std::int64_t i) { return i * 1'000'000'000 / 11'000; }
Message accel(std::int64_t i) {
  const double t = tipcast::time_to_seconds(accel_time(i));
  return msg(accel_time(i), tipcast::Vector3{std::sin(2 * M_PI * 7 * t), std::cos(2 * M_PI * 13 * t),
                                             static_cast<double>(i)});
}

const json& topic(const json& doc, const std::string& channel) { return doc.at("topics").at(channel); }
std::vector<double> times(const json& doc, const std::string& channel) {
  return topic(doc, channel).at("t").get<std::vector<double>>();
}

TEST(HistoryBuckets, CountMinAndMaxOfAnElevenKilohertzStreamMatchABruteForceReference) {
  History h(graph(), 30.0, 0.01);
  constexpr std::int64_t kSamples = 11'000 * 2;  // 2 s: 200 buckets of 110 samples
  struct Ref {
    int n = 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  };
  std::map<std::int64_t, Ref> ref;
  for (std::int64_t i = 0; i < kSamples; ++i) {
    const Message m = accel(i);
    h.add(kAccel, m);
    Ref& r = ref[m.t / 10'000'000];
    ++r.n;
    const auto& v = m.as<tipcast::Vector3>();
    const double f[3] = {v.x, v.y, v.z};
    for (int k = 0; k < 3; ++k) r.lo[k] = std::min(r.lo[k], f[k]), r.hi[k] = std::max(r.hi[k], f[k]);
  }
  const json doc = h.to_json({"/rig/accel"}, std::nullopt, 2.0);
  const json& a = topic(doc, "/rig/accel");
  EXPECT_EQ(a["type"], "vector3");
  EXPECT_EQ(a["fields"], json({"x", "y", "z"}));
  ASSERT_EQ(a["t"].size(), 200u);
  ASSERT_EQ(ref.size(), 200u);
  std::size_t i = 0;
  for (const auto& [bucket, r] : ref) {
    EXPECT_DOUBLE_EQ(a["t"][i].get<double>(), bucket * 0.01);
    EXPECT_EQ(a["n"][i], 110) << "bucket " << bucket;
    EXPECT_EQ(a["n"][i], r.n);
    const char* names[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a["min"][names[k]][i].get<double>(), r.lo[k]) << names[k] << " bucket " << bucket;
      EXPECT_EQ(a["max"][names[k]][i].get<double>(), r.hi[k]) << names[k] << " bucket " << bucket;
    }
    // z is the sample index: a bucket holds samples 110 b .. 110 b + 109 exactly.
    EXPECT_EQ(a["min"]["z"][i], 110 * bucket);
    EXPECT_EQ(a["max"]["z"][i], 110 * bucket + 109);
    ++i;
  }
  EXPECT_EQ(h.stats().late_drops, 0u);
}

TEST(HistoryRing, HoldsAtMostTheWindowAndWrapsOldestFirst) {
  History h(graph(), 1.0, 0.1);
  EXPECT_EQ(h.buckets_per_topic(), 10u);
  // 25 buckets, 3 messages each: only the last 10 remain, oldest first, across the wrap.
  for (int b = 0; b < 25; ++b) {
    for (int k = 0; k < 3; ++k) h.add(kVoltage, scalar(b * 0.1 + 0.01 + k * 0.03, b + k));
  }
  const json doc = h.to_json({}, std::nullopt, 2.5);
  const json& v = topic(doc, "/rig/voltage");
  ASSERT_EQ(v["t"].size(), 10u);
  for (int i = 0; i < 10; ++i) {
    const int b = 15 + i;
    EXPECT_DOUBLE_EQ(v["t"][i].get<double>(), b * 0.1);
    EXPECT_EQ(v["n"][i], 3);
    EXPECT_EQ(v["min"]["value"][i], b);
    EXPECT_EQ(v["max"]["value"][i], b + 2);
  }
  // A jump forward past the whole window forgets everything before it.
  h.add(kVoltage, scalar(10.05, 42));
  const json after = h.to_json({"/rig/voltage"}, std::nullopt, 10.1);
  EXPECT_EQ(times(after, "/rig/voltage"), std::vector<double>({10.0}));
  EXPECT_EQ(topic(after, "/rig/voltage")["n"], json({1}));
}

TEST(HistoryRing, LateMessagesFoldIntoTheirBucketOrAreDroppedAndCounted) {
  History h(graph(), 1.0, 0.1);  // 10 buckets
  h.add(kVoltage, scalar(2.05, 5));  // bucket 20: the ring holds buckets 11 .. 20
  h.add(kVoltage, scalar(1.55, 7));  // bucket 15, late but in the ring: a new bucket
  h.add(kVoltage, scalar(2.01, 9));  // bucket 20 again: folded into it
  h.add(kVoltage, scalar(2.09, 1));
  h.add(kVoltage, scalar(1.05, 3));  // bucket 10: older than the ring, dropped
  h.add(kVoltage, scalar(1.15, 4));  // bucket 11: the ring's oldest, kept
  const json doc = h.to_json({"/rig/voltage"}, std::nullopt, 2.1);
  const json& v = topic(doc, "/rig/voltage");
  EXPECT_EQ(times(doc, "/rig/voltage"), std::vector<double>({1.1, 1.5, 2.0}));
  EXPECT_EQ(v["n"], json({1, 1, 3}));
  EXPECT_EQ(v["min"]["value"], json({4.0, 7.0, 1.0}));
  EXPECT_EQ(v["max"]["value"], json({4.0, 7.0, 9.0}));
  EXPECT_EQ(h.stats().late_drops, 1u);
}

TEST(HistorySeconds, KeepsTheBucketsWithinSecondsOfTheNewestOfAnyTopicAndClampsToTheWindow) {
  History h(graph(), 1.0, 0.1);
  for (int b = 0; b < 10; ++b) h.add(kVoltage, scalar(b * 0.1 + 0.05, b));
  for (int b = 3; b <= 5; ++b) h.add(kEncoder, msg(ns(b * 0.1 + 0.05), tipcast::Count{b}));

  json doc = h.to_json({}, 0.3, 1.0);  // buckets 7, 8, 9 of the whole history
  EXPECT_EQ(times(doc, "/rig/voltage"), std::vector<double>({0.7, 0.8, 0.9}));
  EXPECT_TRUE(topic(doc, "/rig/encoder")["t"].empty());
  EXPECT_EQ(topic(doc, "/rig/encoder")["min"]["count"], json::array());
  doc = h.to_json({}, 0.25, 1.0);  // a part of a bucket counts as the bucket
  EXPECT_EQ(times(doc, "/rig/voltage"), std::vector<double>({0.7, 0.8, 0.9}));
  doc = h.to_json({}, 0.55, 1.0);
  EXPECT_EQ(times(doc, "/rig/voltage").size(), 6u);
  EXPECT_EQ(times(doc, "/rig/encoder"), std::vector<double>({0.4, 0.5}));
  doc = h.to_json({}, 1000.0, 1.0);  // clamped to the window
  EXPECT_EQ(times(doc, "/rig/voltage").size(), 10u);
  EXPECT_EQ(times(doc, "/rig/encoder").size(), 3u);

  for (double bad : {0.0, -1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_THROW(h.to_json({}, bad, 1.0), std::invalid_argument) << bad;
  }
}

TEST(HistoryChannels, OnlyTheAskedTopicsAndUnknownOrImageChannelsListedOnce) {
  History h(graph(), 1.0, 0.1);
  h.add(kVoltage, scalar(0.05, 1));
  h.add(kAccel, accel(0));
  EXPECT_FALSE(h.keeps(kCamera));
  EXPECT_TRUE(h.keeps(kEvents));
  EXPECT_TRUE(h.keeps(kEstimate));
  EXPECT_FALSE(h.keeps(-1));
  EXPECT_FALSE(h.keeps(99));
  h.add(kCamera, msg(ns(0.05), tipcast::Image{}));  // not kept: ignored
  h.add(99, scalar(0.05, 1));                        // no such topic: ignored

  const json doc = h.to_json({"/rig/voltage", "/no/such", "/rig/camera", "rig/accel", "/no/such", "/rig/voltage"},
                             std::nullopt, 0.1);
  EXPECT_EQ(doc["topics"].size(), 1u);
  EXPECT_TRUE(doc["topics"].contains("/rig/voltage"));
  EXPECT_EQ(doc["unknown"], json({"/no/such", "/rig/camera", "rig/accel"}));
  EXPECT_FALSE(doc.contains("events"));  // not asked for

  const json all = h.to_json({}, std::nullopt, 0.1);
  std::vector<std::string> names;
  for (const auto& [name, value] : all["topics"].items()) names.push_back(name);
  EXPECT_EQ(names, std::vector<std::string>({"/fusion/estimate", "/predictor/prediction", "/rig/accel",
                                             "/rig/encoder", "/rig/truth", "/rig/voltage"}));
  EXPECT_EQ(all["unknown"], json::array());
  EXPECT_TRUE(all.contains("events"));

  // A message of the wrong type for its topic is dropped and counted.
  h.add(kVoltage, accel(1));
  EXPECT_EQ(h.stats().type_mismatches, 1u);
  EXPECT_EQ(topic(h.to_json({"/rig/voltage"}, std::nullopt, 0.1), "/rig/voltage")["n"], json({1}));
}

TEST(HistoryNonFinite, NanAndInfinityAreSkippedPerFieldAndTheDocumentStaysValidJson) {
  History h(graph(), 1.0, 0.1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  h.add(kEstimate, msg(ns(0.01), tipcast::Estimate{nan, 1.0, INFINITY}));
  h.add(kEstimate, msg(ns(0.02), tipcast::Estimate{2.0, nan, -INFINITY}));
  h.add(kEstimate, msg(ns(0.03), tipcast::Estimate{-3.0, 5.0, nan}));
  h.add(kEstimate, msg(ns(0.15), tipcast::Estimate{nan, nan, nan}));  // bucket 1: no finite value at all
  const std::string text = h.to_json({"/fusion/estimate"}, std::nullopt, 0.2).dump();
  const json doc = json::parse(text);  // throws if the dump were not valid JSON
  const json& e = topic(doc, "/fusion/estimate");
  EXPECT_EQ(e["n"], json({3, 1}));
  EXPECT_EQ(e["min"]["value"], json({-3.0, nullptr}));
  EXPECT_EQ(e["max"]["value"], json({2.0, nullptr}));
  EXPECT_EQ(e["min"]["rate"], json({1.0, nullptr}));
  EXPECT_EQ(e["max"]["rate"], json({5.0, nullptr}));
  EXPECT_EQ(e["min"]["variance"], json({nullptr, nullptr}));  // only infinities and NaN
  EXPECT_EQ(e["max"]["variance"], json({nullptr, nullptr}));
  EXPECT_EQ(h.stats().nonfinite_values, 8u);
}

TEST(HistoryEvents, KeepsTheLastTwoHundredTextsInOrder) {
  History h(graph(), 30.0, 0.01);
  for (int i = 0; i < 450; ++i) h.add(kEvents, msg(ns(i * 0.01), tipcast::make_event("event " + std::to_string(i))));
  const json doc = h.to_json({"/runtime/events"}, std::nullopt, 5.0);
  EXPECT_TRUE(doc["topics"].empty());
  EXPECT_EQ(doc["unknown"], json::array());
  const json& events = doc["events"];
  ASSERT_EQ(events.size(), History::kMaxEvents);
  for (std::size_t k = 0; k < events.size(); ++k) {
    const int i = 250 + static_cast<int>(k);
    EXPECT_EQ(events[k]["text"], "event " + std::to_string(i));
    EXPECT_DOUBLE_EQ(events[k]["t"].get<double>(), i * 0.01);
  }
  // `seconds` applies to the events too: the last 0.5 s are 50 of them.
  EXPECT_EQ(h.to_json({"/runtime/events"}, 0.5, 5.0)["events"].size(), 50u);
}

TEST(HistoryJson, TheDocumentIsLaidOutExactlyAsTheSpec) {
  History h(graph(), 1.0, 0.5);
  h.add(kVoltage, scalar(0.1, 2.0));
  h.add(kVoltage, scalar(0.2, 3.0));
  h.add(kVoltage, scalar(0.7, 1.0));
  h.add(kPrediction, msg(ns(0.3), tipcast::Prediction{ns(0.45), 0.01, 1e-6}));
  h.add(kEncoder, msg(ns(0.6), tipcast::Count{7}));
  h.add(kTruth, msg(ns(0.6), tipcast::Truth{1, 2, 3, 4, 5, 6}));
  h.add(kEvents, msg(ns(0.2), tipcast::make_event("hello")));
  const double t_target = tipcast::time_to_seconds(ns(0.45));  // as message_to_json writes it
  const json expected = {
      {"window_s", 1.0},
      {"bucket_s", 0.5},
      {"now_s", 0.75},
      {"topics",
       {{"/rig/voltage",
         {{"type", "scalar"}, {"fields", {"value"}}, {"t", {0.0, 0.5}}, {"n", {2, 1}},
          {"min", {{"value", {2.0, 1.0}}}}, {"max", {{"value", {3.0, 1.0}}}}}},
        {"/predictor/prediction",
         {{"type", "prediction"}, {"fields", {"t_target", "value", "variance"}}, {"t", {0.0}}, {"n", {1}},
          {"min", {{"t_target", {t_target}}, {"value", {0.01}}, {"variance", {1e-6}}}},
          {"max", {{"t_target", {t_target}}, {"value", {0.01}}, {"variance", {1e-6}}}}}},
        {"/rig/encoder",
         {{"type", "count"}, {"fields", {"count"}}, {"t", {0.5}}, {"n", {1}},
          {"min", {{"count", {7}}}}, {"max", {{"count", {7}}}}}},
        {"/rig/truth",
         {{"type", "truth"}, {"fields", {"tip_w", "tip_w_dot", "tip_w_ddot", "base_d", "base_v", "base_a"}},
          {"t", {0.5}}, {"n", {1}},
          {"min", {{"tip_w", {1}}, {"tip_w_dot", {2}}, {"tip_w_ddot", {3}}, {"base_d", {4}}, {"base_v", {5}}, {"base_a", {6}}}},
          {"max", {{"tip_w", {1}}, {"tip_w_dot", {2}}, {"tip_w_ddot", {3}}, {"base_d", {4}}, {"base_v", {5}}, {"base_a", {6}}}}}},
        {"/rig/accel",
         {{"type", "vector3"}, {"fields", {"x", "y", "z"}}, {"t", json::array()}, {"n", json::array()},
          {"min", {{"x", json::array()}, {"y", json::array()}, {"z", json::array()}}},
          {"max", {{"x", json::array()}, {"y", json::array()}, {"z", json::array()}}}}},
        {"/fusion/estimate",
         {{"type", "estimate"}, {"fields", {"value", "rate", "variance"}}, {"t", json::array()}, {"n", json::array()},
          {"min", {{"value", json::array()}, {"rate", json::array()}, {"variance", json::array()}}},
          {"max", {{"value", json::array()}, {"rate", json::array()}, {"variance", json::array()}}}}}}},
      {"events", json::array({{{"t", 0.2}, {"text", "hello"}}})},
      {"unknown", json::array()},
  };
  const json doc = h.to_json({}, std::nullopt, 0.75);
  EXPECT_EQ(doc, expected) << doc.dump(1);
  // Bucket starts are exact decimals, not sums of 0.1s.
  History fine(graph(), 1.0, 0.1);
  fine.add(kVoltage, scalar(0.35, 1.0));
  EXPECT_EQ(fine.to_json({"/rig/voltage"}, std::nullopt, 0.4)["topics"]["/rig/voltage"]["t"].dump(), "[0.3]");
}

TEST(HistoryAdd, AllocatesNothing) {
  History h(graph(), 1.0, 0.01);
  std::vector<Message> messages;
  for (int i = 0; i < 30'000; ++i) messages.push_back(accel(i));  // 2.7 s: the ring wraps
  const Message event = msg(ns(0.5), tipcast::make_event("set /fusion/type 3"));
  const Message truth = msg(ns(0.5), tipcast::Truth{});
  const Message late = msg(ns(0.0), tipcast::Truth{});
  g_allocations = 0;
  g_counting = true;
  const auto start = std::chrono::steady_clock::now();
  for (const Message& m : messages) h.add(kAccel, m);
  const std::chrono::duration<double, std::nano> took = std::chrono::steady_clock::now() - start;
  for (int i = 0; i < 300; ++i) h.add(kEvents, event);
  h.add(kTruth, truth);
  h.add(kTruth, late);
  g_counting = false;
  EXPECT_EQ(g_allocations, 0u);
  std::cout << "add: " << took.count() / messages.size() << " ns a message (11 kHz vector3)\n";
  EXPECT_EQ(topic(h.to_json({"/rig/accel"}, std::nullopt, 3.0), "/rig/accel")["t"].size(), 100u);
}

TEST(HistoryThreads, OneThreadAddsWhileAnotherReadsConsistentDocuments) {
  History h(graph(), 1.0, 0.01);
  // At least 3 s (the ring wraps three times), and on until the reader has read 3 times.
  constexpr std::int64_t kSamples = 11'000 * 3;
  std::atomic<bool> done{false};
  std::atomic<int> reads{0};
  std::int64_t last = 0;
  std::thread writer([&] {
    std::int64_t i = 0;
    for (; i < kSamples || reads.load() < 3; ++i) {
      h.add(kAccel, accel(i));
      if (i % 11 == 0) h.add(kVoltage, msg(accel_time(i), tipcast::Scalar{static_cast<double>(i)}));
      if (i % 1100 == 0) h.add(kEvents, msg(accel_time(i), tipcast::make_event("tick")));
    }
    last = i - 1;
    done = true;
  });
  // The checks of one document; the first broken one, or nothing.
  const auto broken = [](const json& doc) -> std::string {
    for (const char* channel : {"/rig/accel", "/rig/voltage"}) {
      const json& a = topic(doc, channel);
      const int most = std::string(channel) == "/rig/accel" ? 110 : 10;
      if (a["t"].size() > 100u) return std::string(channel) + ": more buckets than the ring";
      for (std::size_t i = 0; i < a["t"].size(); ++i) {
        if (i > 0 && !(a["t"][i - 1].get<double>() < a["t"][i].get<double>())) return std::string(channel) + ": t not increasing";
        if (a["n"][i].get<int>() < 1 || a["n"][i].get<int>() > most) return std::string(channel) + ": n " + a["n"][i].dump();
        for (const auto& [field, lo] : a["min"].items()) {
          if (!(lo[i].get<double>() <= a["max"][field][i].get<double>())) return std::string(channel) + ": min > max";
        }
      }
    }
    if (doc["events"].size() > History::kMaxEvents) return "too many events";
    return {};
  };
  std::string error;
  while (!done) {
    const std::string e = broken(h.to_json({}, std::nullopt, 0.0));
    if (error.empty()) error = e;
    ++reads;
  }
  writer.join();
  EXPECT_EQ(error, "");
  const json after = h.to_json({}, std::nullopt, 3.0);
  EXPECT_EQ(topic(after, "/rig/accel")["t"].size(), 100u);
  EXPECT_EQ(topic(after, "/rig/accel")["max"]["z"].back(), last);
  EXPECT_EQ(topic(after, "/rig/accel")["n"].back(), last % 110 + 1);
  EXPECT_EQ(after["events"].size(), std::min<std::size_t>(History::kMaxEvents, last / 1100 + 1));
  EXPECT_GE(reads.load(), 3);
}

TEST(HistoryConstruct, RefusesWindowsAndBucketsItCannotKeep) {
  const Graph g = graph();
  EXPECT_THROW(History(g, 0.0, 0.01), std::invalid_argument);
  EXPECT_THROW(History(g, -30.0, 0.01), std::invalid_argument);
  EXPECT_THROW(History(g, std::nan(""), 0.01), std::invalid_argument);
  EXPECT_THROW(History(g, 30.0, 0.0), std::invalid_argument);
  EXPECT_THROW(History(g, 30.0, 60.0), std::invalid_argument);
  EXPECT_THROW(History(g, 30.0, 1e-7), std::invalid_argument);
  EXPECT_THROW(History(g, 1e6, 0.001), std::invalid_argument);  // 1e9 buckets
  EXPECT_EQ(History(g, 30.0, 0.01).buckets_per_topic(), 3000u);
  EXPECT_EQ(History(g, 1.0, 0.3).buckets_per_topic(), 4u);  // ceil
}

TEST(HistoryMemory, DefaultPipelineAtThirtySecondsInTenMillisecondBuckets) {
  std::ifstream in(std::string(TIPCAST_SOURCE_DIR) + "/pipelines/default.yaml");
  std::stringstream yaml;
  yaml << in.rdbuf();
  const Graph g = tipcast_test::build_pipeline(yaml.str(), std::string(TIPCAST_SOURCE_DIR) + "/pipelines/default.yaml");
  History h(g, 30.0, 0.01);
  std::size_t kept = 0, rings = 0;
  for (std::size_t i = 1; i < g.topics.size(); ++i) {
    if (!h.keeps(static_cast<int>(i))) continue;
    ++kept;
    const std::size_t fields = tipcast::csv_columns(g.topics[i].type).size() - 1;  // minus t
    rings += 3000 * (sizeof(std::int64_t) + sizeof(std::uint32_t) + 2 * sizeof(double) * fields);
  }
  std::cout << "pipelines/default.yaml: " << g.topics.size() << " topics, " << kept << " kept, memory_bytes "
            << h.memory_bytes() << " (" << h.memory_bytes() / 1024.0 / 1024.0 << " MiB)\n";
  RecordProperty("memory_bytes", static_cast<int>(h.memory_bytes()));
  EXPECT_GE(kept, 10u);
  EXPECT_GE(h.memory_bytes(), rings);
  EXPECT_LE(h.memory_bytes(), rings + 64 * 1024);  // the rings are all of it

  // A full window (one message in every bucket of every kept topic): the largest document.
  const auto start = std::chrono::steady_clock::now();
  for (std::int64_t b = 0; b < 3000; ++b) {
    for (std::size_t i = 1; i < g.topics.size(); ++i) {
      if (!h.keeps(static_cast<int>(i))) continue;
      Message m;
      m.t = b * 10'000'000 + 5'000'000;
      switch (g.topics[i].type) {
        case MessageType::scalar: m.payload = tipcast::Scalar{1.0 * b}; break;
        case MessageType::vector3: m.payload = tipcast::Vector3{1.0 * b, 2.0, 3.0}; break;
        case MessageType::count: m.payload = tipcast::Count{b}; break;
        case MessageType::truth: m.payload = tipcast::Truth{1.0 * b, 2, 3, 4, 5, 6}; break;
        case MessageType::estimate: m.payload = tipcast::Estimate{1.0 * b, 2, 3}; break;
        case MessageType::prediction: m.payload = tipcast::Prediction{m.t + 150'000'000, 1.0 * b, 3}; break;
        default: continue;
      }
      h.add(static_cast<int>(i), m);
    }
  }
  const auto filled = std::chrono::steady_clock::now();
  const json doc = h.to_json({}, std::nullopt, 30.0);
  const auto built = std::chrono::steady_clock::now();
  const std::string text = doc.dump();
  const auto dumped = std::chrono::steady_clock::now();
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::cout << "full window: document " << text.size() << " bytes; add " << ms(filled - start) * 1e6 / (3000.0 * kept)
            << " ns each, to_json " << ms(built - filled) << " ms, dump " << ms(dumped - built) << " ms\n";
  EXPECT_EQ(doc["topics"].size(), kept);
  for (const auto& [name, t] : doc["topics"].items()) EXPECT_EQ(t["t"].size(), 3000u) << name;
}

// GET /api/history's route.
namespace routes = tipcast::server::http_routes;
routes::Route route(const std::string& target, boost::beast::http::verb verb = boost::beast::http::verb::get) {
  routes::Request req{verb, target, 11};
  return routes::route(req);
}

TEST(HistoryRoute, ParsesTopicsAndSecondsAndRefusesABadSeconds) {
  using Kind = routes::Route::Kind;
  auto r = route("/api/history");
  EXPECT_EQ(r.kind, Kind::history);
  EXPECT_TRUE(r.topics.empty());
  EXPECT_FALSE(r.seconds);

  r = route("/api/history?topics=%2Frig%2Ftruth,/fusion/estimate,,&seconds=12.5");
  EXPECT_EQ(r.kind, Kind::history);
  EXPECT_EQ(r.topics, std::vector<std::string>({"/rig/truth", "/fusion/estimate"}));
  ASSERT_TRUE(r.seconds);
  EXPECT_EQ(*r.seconds, 12.5);
  EXPECT_EQ(route("/api/history?seconds=30", boost::beast::http::verb::head).kind, Kind::history);
  EXPECT_EQ(route("/api/history?topics=", boost::beast::http::verb::get).topics.size(), 0u);

  for (const char* bad : {"0", "-1", "abc", "1e999", "nan", "inf", "5s", ""}) {
    r = route(std::string("/api/history?seconds=") + bad);
    EXPECT_EQ(r.kind, Kind::bad_request) << bad;
    EXPECT_NE(r.error.find("seconds must be a positive number"), std::string::npos) << r.error;
  }
  // The other routes are as they were.
  EXPECT_EQ(route("/api/graph").kind, Kind::graph);
  EXPECT_EQ(route("/healthz").kind, Kind::healthz);
  EXPECT_EQ(route("/api/history/more").kind, Kind::not_found);
  EXPECT_EQ(route("/api/history", boost::beast::http::verb::post).kind, Kind::method_not_allowed);
}

}  // namespace
