// One client's backlog: the data messages encoded for it and not yet written, in the
// order the pipeline published them, bounded in messages and in payload bytes (the
// Foxglove bridges' message_backlog_size and send_buffer_limit). Past either bound the
// oldest go first, counted per topic for the client's once-a-second report.
//
// A ring that grows by doubling up to its message bound and never shrinks, so once a
// client's traffic has been seen, queueing a message allocates nothing (the payload is the
// one encoding shared by every client). Not thread-safe: the session guards it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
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

  /// Queues a message, first dropping the oldest while either bound would be passed.
  void push(OutgoingMessage&& m) {
    const std::size_t size = m.payload ? m.payload->size() : 0;
    while (count_ > 0 && (count_ >= max_messages_ || bytes_ + size > max_bytes_)) drop_oldest();
    if (count_ == ring_.size()) grow();
    ring_[(head_ + count_) % ring_.size()] = std::move(m);
    ++count_;
    bytes_ += size;
  }

  bool empty() const { return count_ == 0; }
  std::size_t size() const { return count_; }
  std::size_t bytes() const { return bytes_; }
  const OutgoingMessage& front() const { return ring_[head_]; }

  /// Moves the oldest message out.
  OutgoingMessage pop() {
    OutgoingMessage m = std::move(ring_[head_]);
    head_ = (head_ + 1) % ring_.size();
    --count_;
    bytes_ -= m.payload ? m.payload->size() : 0;
    return m;
  }

  /// Drops every message of one subscription (unsubscribed: nothing of it may follow).
  void remove_subscription(std::uint32_t subscription) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      auto& m = ring_[(head_ + i) % ring_.size()];
      if (m.subscription == subscription) {
        bytes_ -= m.payload ? m.payload->size() : 0;
        m.payload.reset();
        continue;
      }
      if (kept != i) ring_[(head_ + kept) % ring_.size()] = std::move(m);
      ++kept;
    }
    for (std::size_t i = kept; i < count_; ++i) ring_[(head_ + i) % ring_.size()].payload.reset();
    count_ = kept;
  }

  void clear() {
    while (count_ > 0) pop();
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
  void drop_oldest() {
    const OutgoingMessage m = pop();
    if (m.topic >= 0 && static_cast<std::size_t>(m.topic) < drops_.size()) ++drops_[m.topic];
    ++drops_total_;
  }

  void grow() {
    const std::size_t capacity = std::min(max_messages_, std::max<std::size_t>(64, ring_.size() * 2));
    std::vector<OutgoingMessage> bigger(capacity);
    for (std::size_t i = 0; i < count_; ++i) bigger[i] = std::move(ring_[(head_ + i) % ring_.size()]);
    ring_.swap(bigger);
    head_ = 0;
  }

  const std::size_t max_messages_, max_bytes_;
  std::vector<OutgoingMessage> ring_;
  std::size_t head_ = 0, count_ = 0, bytes_ = 0;
  std::vector<std::uint64_t> drops_;
  std::uint64_t drops_total_ = 0;
};

}  // namespace tipcast::server
