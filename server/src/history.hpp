// The server's recent history of every numeric topic, served by GET /api/history so that a
// dashboard opened mid-run sees the last window_s seconds at once (docs/server.md).
//
// What: per topic, a ring of time buckets of bucket_s seconds by capture time `t`. A bucket
// holds the number of messages in it and the min and max of every field of the topic's type
// (tipcast/payload_fields.hpp: the names message_to_json gives them, a time in seconds).
// The events topic (topic 0, runtime/events) keeps instead its last kMaxEvents texts with
// their `t`. Images, other event topics and `any` topics are not kept.
//
// Bounds: ceil(window_s / bucket_s) buckets per kept topic (at most kMaxBuckets), all
// allocated by the constructor; add() never allocates. A bucket costs 12 bytes plus 16 per
// field: pipelines/default.yaml (25 numeric topics) takes 2.6 MiB at 30 s in 0.01 s buckets
// (memory_bytes(); tests/server/history_test.cpp prints it).
//
// Late and out-of-order messages: a message whose bucket is older than the topic's newest is
// folded into its bucket while that bucket is still in the ring (camera frames arrive late);
// one older than the ring is dropped and counted (stats().late_drops). A message newer than
// the ring's newest bucket moves the ring forward, forgetting the buckets it passes.
//
// Non-finite values (NaN, +-inf) never enter min or max: each field skips them on its own
// (counted in stats().nonfinite_values), and the message still counts in `n`. A bucket in
// which a field had no finite value at all shows `null` for that field's min and max, so
// the document is always valid JSON (nlohmann would write null for NaN anyway; here it is
// the documented meaning, not an accident).
//
// Threads: add() and to_json() may run at the same time on different threads (the hub's
// drain adds, an HTTP handler reads). Each topic has its own mutex; add() holds it for a
// few stores, to_json() only while it copies that topic's ring, never while it builds JSON.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "tipcast/graph.hpp"
#include "tipcast/sdk/message.hpp"
#include "tipcast/payload_fields.hpp"

namespace tipcast::server {

class History {
 public:
  static constexpr std::size_t kMaxEvents = 200;        ///< texts kept of runtime/events
  static constexpr std::size_t kMaxBuckets = 100'000;   ///< per topic: window_s / bucket_s at most
  static constexpr std::size_t kMaxFields = kMaxPayloadFields;  ///< fields of the widest type

  /// Keeps every numeric topic of `graph` for `window_s` seconds in buckets of `bucket_s`.
  /// Throws std::invalid_argument when either is not a finite positive number, when the
  /// bucket is shorter than 1 us or longer than the window, or when the window needs more
  /// than kMaxBuckets buckets.
  History(const Graph& graph, double window_s, double bucket_s);

  History(const History&) = delete;
  History& operator=(const History&) = delete;

  /// Adds one message published on `topic` (a topic index of the graph). Ignores topics
  /// that are not kept; a message whose type is not its topic's is dropped and counted.
  /// Thread-safe, allocation-free.
  void add(int topic, const Message& msg);

  /// The GET /api/history document (notes/issue17_api.md):
  ///   {"window_s", "bucket_s", "now_s",
  ///    "topics": {"/NODE/OUTPUT": {"type", "fields": [...], "t": [...], "n": [...],
  ///                                "min": {"FIELD": [...]}, "max": {"FIELD": [...]}}},
  ///    "events": [{"t", "text"}],   // when runtime/events is asked for (or nothing is)
  ///    "unknown": ["/no/such"]}
  /// `channels`: channel names ("/" + topic name); empty means every kept topic. Names not
  /// in the graph or not kept (images) are listed in `unknown`. `seconds`: only buckets
  /// within that many seconds of the newest bucket of the whole history, so that every
  /// topic covers the same span; nothing means the whole window, more than the window is
  /// clamped to it. `events` are the last kMaxEvents whatever their age (a parameter set
  /// a minute ago still explains the plot), and only those within `seconds` when it is given. Only non-empty buckets are listed, oldest first; `t` is a
  /// bucket's start. `now_s` is written as given. Throws std::invalid_argument for a
  /// `seconds` that is not a finite positive number. Thread-safe.
  nlohmann::json to_json(const std::vector<std::string>& channels, std::optional<double> seconds,
                         double now_s) const;

  /// Bytes this history holds: its rings and names (fixed by the constructor) and the event
  /// texts it keeps alive (at most kMaxEvents of them). Thread-safe.
  std::size_t memory_bytes() const;

  /// True for topics of a numeric type and for the events topic (topic 0).
  bool keeps(int topic) const;

  struct Stats {
    std::uint64_t late_drops = 0;       ///< messages older than their topic's ring
    std::uint64_t type_mismatches = 0;  ///< messages whose type is not their topic's
    std::uint64_t nonfinite_values = 0; ///< field values skipped because NaN or infinite
  };
  Stats stats() const;

  double window_s() const { return window_s_; }
  double bucket_s() const { return bucket_s_; }
  std::size_t buckets_per_topic() const { return buckets_; }

 private:
  struct Ring {
    std::string channel;  ///< "/" + topic name
    MessageType type = MessageType::scalar;
    std::size_t fields = 0;
    mutable std::mutex mutex;
    std::int64_t newest = 0;  ///< newest bucket index seen; valid when any
    bool any = false;
    std::vector<std::int64_t> index;  ///< per slot: the bucket index it holds
    std::vector<std::uint32_t> count; ///< per slot: messages (0: empty)
    std::vector<double> minmax;       ///< per slot, per field: min, max
    std::uint64_t late_drops = 0, nonfinite = 0;
  };
  struct EventEntry {
    Time t = 0;
    std::shared_ptr<const std::string> text;
  };
  struct Events {
    mutable std::mutex mutex;
    std::array<EventEntry, kMaxEvents> ring;
    std::size_t next = 0, size = 0;
  };

  std::int64_t bucket_of(Time t) const;
  void note_newest(std::int64_t bucket);

  double window_s_, bucket_s_;
  Time bucket_ns_;
  std::size_t buckets_;
  std::vector<std::unique_ptr<Ring>> rings_;  ///< per topic; null when not kept
  std::unique_ptr<Events> events_;            ///< topic 0, when the graph has it
  std::atomic<std::int64_t> newest_;          ///< newest bucket index of any topic
  std::atomic<std::uint64_t> type_mismatches_{0};
};

}  // namespace tipcast::server
