#include "history.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>

namespace tipcast::server {

namespace {

using nlohmann::json;

constexpr std::int64_t kNone = std::numeric_limits<std::int64_t>::min();
constexpr double kInf = std::numeric_limits<double>::infinity();

// A topic's fields are the payload_fields() of its type (message_to_json's names, without t,
// t_avail and seq), each kept as a double: a time in seconds, an integer converted.

// Exact seconds of a whole number of nanoseconds: 0.3, not 0.30000000000000004.
double seconds_of(std::int64_t ns) { return static_cast<double>(ns) / static_cast<double>(kNanosPerSecond); }

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

History::History(const Graph& graph, double window_s, double bucket_s)
    : window_s_(window_s), bucket_s_(bucket_s), newest_(kNone) {
  if (!std::isfinite(window_s) || window_s <= 0.0) {
    throw std::invalid_argument("history: the window must be a positive number of seconds, not " +
                                std::to_string(window_s));
  }
  if (!std::isfinite(bucket_s) || bucket_s < 1e-6 || bucket_s > window_s) {
    throw std::invalid_argument("history: the bucket must be between 1 us and the window (" +
                                std::to_string(window_s) + " s), not " + std::to_string(bucket_s) + " s");
  }
  if (window_s / bucket_s > static_cast<double>(kMaxBuckets)) {
    throw std::invalid_argument("history: " + std::to_string(window_s) + " s in buckets of " +
                                std::to_string(bucket_s) + " s is more than " + std::to_string(kMaxBuckets) +
                                " buckets per topic");
  }
  bucket_ns_ = seconds_to_time(bucket_s);
  const Time window_ns = seconds_to_time(window_s);
  buckets_ = static_cast<std::size_t>((window_ns + bucket_ns_ - 1) / bucket_ns_);

  rings_.resize(graph.topics.size());
  for (std::size_t i = 0; i < graph.topics.size(); ++i) {
    const Topic& topic = graph.topics[i];
    if (i == 0 && topic.type == MessageType::event) {
      events_ = std::make_unique<Events>();
      continue;
    }
    if (!has_payload_fields(topic.type)) continue;
    auto ring = std::make_unique<Ring>();
    ring->channel = "/" + topic.name;
    ring->type = topic.type;
    ring->fields = payload_fields(topic.type).size();
    ring->index.assign(buckets_, kNone);
    ring->count.assign(buckets_, 0);
    ring->minmax.assign(buckets_ * ring->fields * 2, 0.0);
    rings_[i] = std::move(ring);
  }
}

bool History::keeps(int topic) const {
  if (topic < 0 || static_cast<std::size_t>(topic) >= rings_.size()) return false;
  return topic == 0 ? events_ != nullptr : rings_[topic] != nullptr;
}

std::int64_t History::bucket_of(Time t) const {
  std::int64_t b = t / bucket_ns_;
  if (t % bucket_ns_ < 0) --b;  // floor, also before the run's start
  return b;
}

void History::note_newest(std::int64_t bucket) {
  std::int64_t seen = newest_.load(std::memory_order_relaxed);
  while (bucket > seen && !newest_.compare_exchange_weak(seen, bucket, std::memory_order_relaxed)) {
  }
}

void History::add(int topic, const Message& msg) {
  if (!keeps(topic)) return;
  if (topic == 0) {
    if (msg.type() != MessageType::event) {
      type_mismatches_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    {
      std::lock_guard lock(events_->mutex);
      EventEntry& e = events_->ring[events_->next];
      e.t = msg.t;
      e.text = msg.as<Event>().text;  // shares the text: no allocation
      events_->next = (events_->next + 1) % kMaxEvents;
      events_->size = std::min(events_->size + 1, kMaxEvents);
    }
    note_newest(bucket_of(msg.t));
    return;
  }
  Ring& ring = *rings_[topic];
  if (msg.type() != ring.type) {
    type_mismatches_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  std::array<double, kMaxFields> v{};
  const auto fields = payload_fields(ring.type);
  for (std::size_t f = 0; f < fields.size(); ++f) v[f] = fields[f].read_double(msg.payload);
  const std::int64_t bucket = bucket_of(msg.t);
  const auto n = static_cast<std::int64_t>(buckets_);
  {
    std::lock_guard lock(ring.mutex);
    if (!ring.any || bucket > ring.newest) {
      ring.newest = bucket;
      ring.any = true;
    } else if (bucket <= ring.newest - n) {
      ++ring.late_drops;
      return;
    }
    const auto slot = static_cast<std::size_t>(((bucket % n) + n) % n);
    double* mm = &ring.minmax[slot * ring.fields * 2];
    if (ring.index[slot] != bucket) {  // a bucket's first message: the slot held an older one
      ring.index[slot] = bucket;
      ring.count[slot] = 0;
      for (std::size_t f = 0; f < ring.fields; ++f) mm[2 * f] = kInf, mm[2 * f + 1] = -kInf;
    }
    ++ring.count[slot];
    for (std::size_t f = 0; f < ring.fields; ++f) {
      if (!std::isfinite(v[f])) {
        ++ring.nonfinite;
        continue;
      }
      mm[2 * f] = std::min(mm[2 * f], v[f]);
      mm[2 * f + 1] = std::max(mm[2 * f + 1], v[f]);
    }
  }
  note_newest(bucket);
}

json History::to_json(const std::vector<std::string>& channels, std::optional<double> seconds,
                      double now_s) const {
  std::size_t span = buckets_;
  if (seconds) {
    if (!std::isfinite(*seconds) || *seconds <= 0.0) {
      throw std::invalid_argument("seconds must be a positive number, not " + std::to_string(*seconds));
    }
    if (*seconds < window_s_) {
      const Time s_ns = seconds_to_time(*seconds);
      span = std::clamp<std::size_t>(static_cast<std::size_t>((s_ns + bucket_ns_ - 1) / bucket_ns_), 1, buckets_);
    }
  }
  const std::int64_t newest = newest_.load(std::memory_order_relaxed);
  // The oldest bucket listed; with nothing added yet, nothing is listed.
  const std::int64_t cutoff = newest == kNone ? std::numeric_limits<std::int64_t>::max()
                                              : newest - static_cast<std::int64_t>(span) + 1;

  // Which rings, and whether the events; in topic order when every topic is asked for.
  std::vector<const Ring*> wanted;
  bool want_events = false;
  json unknown = json::array();
  if (channels.empty()) {
    for (const auto& r : rings_) {
      if (r) wanted.push_back(r.get());
    }
    want_events = events_ != nullptr;
  } else {
    const std::string events_channel = std::string("/") + kEventsTopic;
    for (const std::string& name : channels) {
      if (events_ && name == events_channel) {
        want_events = true;
        continue;
      }
      const Ring* found = nullptr;
      for (const auto& r : rings_) {
        if (r && r->channel == name) found = r.get();
      }
      if (found) {
        if (std::find(wanted.begin(), wanted.end(), found) == wanted.end()) wanted.push_back(found);
      } else if (std::find(unknown.begin(), unknown.end(), name) == unknown.end()) {
        unknown.push_back(name);
      }
    }
  }

  json topics = json::object();
  std::vector<std::int64_t> idx;
  std::vector<std::uint32_t> cnt;
  std::vector<double> mm;
  for (const Ring* ring : wanted) {
    idx.clear(), cnt.clear(), mm.clear();
    {
      // Copy only; the JSON is built after the lock is released.
      std::lock_guard lock(ring->mutex);
      if (ring->any) {
        const auto n = static_cast<std::int64_t>(buckets_);
        const std::int64_t lo = std::max(cutoff, ring->newest - n + 1);
        for (std::int64_t b = lo; b <= ring->newest; ++b) {
          const auto slot = static_cast<std::size_t>(((b % n) + n) % n);
          if (ring->index[slot] != b || ring->count[slot] == 0) continue;
          idx.push_back(b);
          cnt.push_back(ring->count[slot]);
          const double* p = &ring->minmax[slot * ring->fields * 2];
          mm.insert(mm.end(), p, p + ring->fields * 2);
        }
      }
    }
    const auto names = payload_fields(ring->type);
    json t = json::array(), n = json::array(), fields = json::array();
    json mins = json::object(), maxs = json::object();
    for (std::size_t i = 0; i < idx.size(); ++i) {
      t.push_back(seconds_of(idx[i] * bucket_ns_));
      n.push_back(cnt[i]);
    }
    for (std::size_t f = 0; f < names.size(); ++f) {
      const std::string name(names[f].name);
      fields.push_back(name);
      json lo = json::array(), hi = json::array();
      for (std::size_t i = 0; i < idx.size(); ++i) {
        lo.push_back(number_or_null(mm[(i * names.size() + f) * 2]));
        hi.push_back(number_or_null(mm[(i * names.size() + f) * 2 + 1]));
      }
      mins[name] = std::move(lo);
      maxs[name] = std::move(hi);
    }
    topics[ring->channel] = {{"type", std::string(message_type_name(ring->type))},
                             {"fields", std::move(fields)},
                             {"t", std::move(t)},
                             {"n", std::move(n)},
                             {"min", std::move(mins)},
                             {"max", std::move(maxs)}};
  }

  json doc = {{"window_s", window_s_}, {"bucket_s", bucket_s_}, {"now_s", now_s}, {"topics", std::move(topics)}};
  if (want_events) {
    std::vector<EventEntry> copy;
    {
      std::lock_guard lock(events_->mutex);
      copy.reserve(events_->size);
      for (std::size_t i = 0; i < events_->size; ++i) {
        copy.push_back(events_->ring[(events_->next + kMaxEvents - events_->size + i) % kMaxEvents]);
      }
    }
    json events = json::array();
    for (const EventEntry& e : copy) {
      if (seconds && newest != kNone && e.t < cutoff * bucket_ns_) continue;
      events.push_back({{"t", seconds_of(e.t)}, {"text", e.text ? *e.text : std::string()}});
    }
    doc["events"] = std::move(events);
  }
  doc["unknown"] = std::move(unknown);
  return doc;
}

std::size_t History::memory_bytes() const {
  std::size_t bytes = sizeof(*this) + rings_.capacity() * sizeof(rings_[0]);
  for (const auto& r : rings_) {
    if (!r) continue;
    bytes += sizeof(Ring) + r->channel.capacity() + r->index.capacity() * sizeof(r->index[0]) +
             r->count.capacity() * sizeof(r->count[0]) + r->minmax.capacity() * sizeof(r->minmax[0]);
  }
  if (events_) {
    bytes += sizeof(Events);
    std::lock_guard lock(events_->mutex);  // the texts it keeps alive (shared with the messages)
    for (const EventEntry& e : events_->ring) {
      if (e.text) bytes += sizeof(std::string) + e.text->capacity();
    }
  }
  return bytes;
}

History::Stats History::stats() const {
  Stats s;
  s.type_mismatches = type_mismatches_.load(std::memory_order_relaxed);
  for (const auto& r : rings_) {
    if (!r) continue;
    std::lock_guard lock(r->mutex);
    s.late_drops += r->late_drops;
    s.nonfinite_values += r->nonfinite;
  }
  return s;
}

}  // namespace tipcast::server
