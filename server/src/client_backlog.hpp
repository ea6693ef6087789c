// One client's backlog: the data messages encoded for it and not yet written, bounded in
// messages and in payload bytes over all its subscriptions (the Foxglove bridges'
// message_backlog_size and send_buffer_limit).
//
// Each subscription has its own queue, and messages leave in the order they were queued
// (the oldest head of all queues first), so a client that keeps up sees publication order.
// Past a bound, the oldest message of the fullest queue goes (by messages for the message
// bound, by bytes for the byte bound): an 11 kHz topic loses before a rare one, and an event
// or a 1 Hz score is not pushed out by a flood. Drops are counted per topic for the
// client's once-a-second report.
//
// The queues are rings that grow by doubling and never shrink, so once a client's traffic
// has been seen, queueing a message allocates nothing (the payload is the one encoding
// shared by every client). Not thread-safe: the session guards it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace tipcast::server {

/// A data message queued for one subscription of one client.
struct OutgoingMessage {
  std::uint32_t subscription = 0;
  int topic = -1;
  std::uint64_t t_ns = 0;
  std::shared_ptr<const std::string> payload;
};

class ClientBacklog {
 public:
  ClientBacklog(std::size_t max_messages, std::size_t max_bytes, std::size_t topics)
      : max_messages_(std::max<std::size_t>(1, max_messages)), max_bytes_(max_bytes), drops_(topics, 0) {}

  void add_subscription(std::uint32_t id, int topic) {
    Queue q;
    q.id = id;
    q.topic = topic;
    queues_.push_back(std::move(q));
  }

  /// Forgets a subscription and what waits for it (nothing of it may follow).
  void remove_subscription(std::uint32_t id) {
    for (auto it = queues_.begin(); it != queues_.end(); ++it) {
      if (it->id != id) continue;
      count_ -= it->count;
      bytes_ -= it->bytes;
      queues_.erase(it);
      return;
    }
  }

  /// Queues a message for subscription `id` (ignored when there is none), first dropping
  /// while either bound would be passed.
  void push(std::uint32_t id, std::uint64_t t_ns, std::shared_ptr<const std::string> payload) {
    Queue* q = find(id);
    if (!q) return;
    const std::size_t size = payload ? payload->size() : 0;
    while (count_ >= max_messages_) drop_from(fullest([](const Queue& x) { return x.count; }));
    while (count_ > 0 && bytes_ + size > max_bytes_) drop_from(fullest([](const Queue& x) { return x.bytes; }));
    q->push(Item{next_seq_++, t_ns, std::move(payload)});
    ++count_;
    bytes_ += size;
  }

  bool empty() const { return count_ == 0; }
  std::size_t size() const { return count_; }
  std::size_t bytes() const { return bytes_; }

  /// Payload bytes of the message pop() would return; the backlog must not be empty.
  std::size_t next_bytes() const { return oldest()->front().size(); }

  /// Moves the oldest message out; the backlog must not be empty.
  OutgoingMessage pop() {
    Queue* q = oldest();
    Item item = q->pop();
    --count_;
    bytes_ -= item.size();
    return OutgoingMessage{q->id, q->topic, item.t_ns, std::move(item.payload)};
  }

  void clear() {
    for (auto& q : queues_) {
      while (q.count > 0) q.pop();
    }
    count_ = bytes_ = 0;
  }

  /// Dropped messages per topic since the last call, and resets them.
  std::vector<std::uint64_t> take_drops() {
    std::vector<std::uint64_t> out(drops_.size(), 0);
    out.swap(drops_);
    return out;
  }
  std::uint64_t drops_total() const { return drops_total_; }
  std::size_t max_messages() const { return max_messages_; }
  std::size_t max_bytes() const { return max_bytes_; }

 private:
  struct Item {
    std::uint64_t seq = 0, t_ns = 0;
    std::shared_ptr<const std::string> payload;
    std::size_t size() const { return payload ? payload->size() : 0; }
  };

  struct Queue {
    std::uint32_t id = 0;
    int topic = -1;
    std::vector<Item> ring;
    std::size_t head = 0, count = 0, bytes = 0;

    const Item& front() const { return ring[head]; }
    void push(Item&& item) {
      if (count == ring.size()) grow();
      bytes += item.size();
      ring[(head + count) % ring.size()] = std::move(item);
      ++count;
    }
    Item pop() {
      Item item = std::move(ring[head]);
      head = (head + 1) % ring.size();
      --count;
      bytes -= item.size();
      return item;
    }
    void grow() {
      std::vector<Item> bigger(std::max<std::size_t>(16, ring.size() * 2));
      for (std::size_t i = 0; i < count; ++i) bigger[i] = std::move(ring[(head + i) % ring.size()]);
      ring.swap(bigger);
      head = 0;
    }
  };

  Queue* find(std::uint32_t id) {
    for (auto& q : queues_) {
      if (q.id == id) return &q;
    }
    return nullptr;
  }

  /// The non-empty queue whose head was queued first.
  Queue* oldest() {
    Queue* best = nullptr;
    for (auto& q : queues_) {
      if (q.count > 0 && (!best || q.front().seq < best->front().seq)) best = &q;
    }
    return best;
  }
  const Queue* oldest() const { return const_cast<ClientBacklog*>(this)->oldest(); }

  /// The queue with the most of `measure`; ties go to the one with the older head.
  template <class Measure>
  Queue* fullest(Measure measure) {
    Queue* best = nullptr;
    for (auto& q : queues_) {
      if (q.count == 0) continue;
      if (!best || measure(q) > measure(*best) || (measure(q) == measure(*best) && q.front().seq < best->front().seq)) {
        best = &q;
      }
    }
    return best;
  }

  void drop_from(Queue* q) {
    const Item item = q->pop();
    --count_;
    bytes_ -= item.size();
    if (q->topic >= 0 && static_cast<std::size_t>(q->topic) < drops_.size()) ++drops_[q->topic];
    ++drops_total_;
  }

  const std::size_t max_messages_, max_bytes_;
  std::vector<Queue> queues_;
  std::size_t count_ = 0, bytes_ = 0;
  std::uint64_t next_seq_ = 0;
  std::vector<std::uint64_t> drops_;
  std::uint64_t drops_total_ = 0;
};

}  // namespace tipcast::server
