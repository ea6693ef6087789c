// ClientBacklog: one client's queued data messages, bounded in messages and bytes.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "client_backlog.hpp"

namespace {

using tipcast::server::ClientBacklog;

std::shared_ptr<const std::string> text(std::size_t bytes) { return std::make_shared<const std::string>(bytes, 'x'); }

TEST(ClientBacklog, MessagesLeaveInTheOrderTheyWereQueuedAcrossSubscriptions) {
  ClientBacklog b(100, 1 << 20, 3);
  b.add_subscription(7, 1);
  b.add_subscription(9, 2);
  const std::vector<std::pair<std::uint32_t, std::uint64_t>> in{{7, 1}, {9, 2}, {9, 3}, {7, 4}, {9, 5}};
  for (const auto& [id, t] : in) b.push(id, t, text(10));
  b.push(42, 6, text(10));  // no such subscription: ignored
  EXPECT_EQ(b.size(), 5u);
  EXPECT_EQ(b.bytes(), 50u);
  for (const auto& [id, t] : in) {
    const auto m = b.pop();
    EXPECT_EQ(m.subscription, id);
    EXPECT_EQ(m.t_ns, t);
    EXPECT_EQ(m.topic, id == 7 ? 1 : 2);
  }
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.bytes(), 0u);
}

// Past the message bound the fullest queue loses its oldest: a flood on one topic never
// pushes out the one message of a rare topic (an event, a score).
TEST(ClientBacklog, AFloodDropsItsOwnOldestNotARareTopic) {
  ClientBacklog b(8, 1 << 20, 3);
  b.add_subscription(1, 0);  // events
  b.add_subscription(2, 1);  // 11 kHz
  b.push(1, 0, text(5));
  for (std::uint64_t t = 1; t <= 100; ++t) b.push(2, t, text(5));
  EXPECT_EQ(b.size(), 8u);
  const auto drops = b.take_drops();
  EXPECT_EQ(drops[0], 0u);
  EXPECT_EQ(drops[1], 93u);
  EXPECT_EQ(b.drops_total(), 93u);
  EXPECT_EQ(b.take_drops()[1], 0u) << "take_drops resets";
  const auto first = b.pop();
  EXPECT_EQ(first.subscription, 1u) << "the event survived and is still first";
  for (std::uint64_t t = 94; t <= 100; ++t) EXPECT_EQ(b.pop().t_ns, t) << "the newest of the flood are kept";
}

TEST(ClientBacklog, TheByteBoundDropsFromTheQueueHoldingTheMostBytes) {
  ClientBacklog b(1000, 1000, 3);
  b.add_subscription(1, 1);  // small messages
  b.add_subscription(2, 2);  // images
  for (std::uint64_t t = 0; t < 10; ++t) b.push(1, t, text(10));
  b.push(2, 10, text(400));
  b.push(2, 11, text(400));
  EXPECT_EQ(b.bytes(), 900u);
  b.push(2, 12, text(400));  // 1300 > 1000: the oldest image goes, not the small ones
  EXPECT_EQ(b.bytes(), 900u);
  const auto drops = b.take_drops();
  EXPECT_EQ(drops[1], 0u);
  EXPECT_EQ(drops[2], 1u);
  // A message larger than the whole bound still goes out alone rather than never.
  b.clear();
  b.push(2, 13, text(5000));
  EXPECT_EQ(b.size(), 1u);
}

TEST(ClientBacklog, RemovingASubscriptionForgetsWhatWaitsForIt) {
  ClientBacklog b(100, 1 << 20, 3);
  b.add_subscription(1, 1);
  b.add_subscription(2, 2);
  for (std::uint64_t t = 0; t < 6; ++t) b.push(t % 2 ? 2 : 1, t, text(3));
  b.remove_subscription(1);
  EXPECT_EQ(b.size(), 3u);
  EXPECT_EQ(b.bytes(), 9u);
  while (!b.empty()) EXPECT_EQ(b.pop().subscription, 2u);
  b.push(1, 9, text(3));
  EXPECT_TRUE(b.empty()) << "a removed subscription takes nothing more";
}

// The rings grow by doubling and wrap: many rounds through a small backlog keep order.
TEST(ClientBacklog, WrapsAndGrowsWithoutLosingOrder) {
  ClientBacklog b(64, 1 << 20, 2);
  b.add_subscription(1, 1);
  std::uint64_t pushed = 0, popped = 0, last = 0;
  for (int round = 0; round < 200; ++round) {
    for (int k = 0; k < 1 + round % 40; ++k) b.push(1, pushed++, text(1));
    for (int k = 0; k < 1 + round % 37 && !b.empty(); ++k) {
      const auto m = b.pop();
      if (popped > 0) {
        EXPECT_GT(m.t_ns, last) << "in order, drops only skip";
      }
      last = m.t_ns;
      ++popped;
    }
  }
  EXPECT_LE(b.size(), 64u);
  EXPECT_GT(b.drops_total(), 0u);
  EXPECT_EQ(popped + b.drops_total() + b.size(), pushed) << "every message is sent, dropped or waiting";
}

}  // namespace
