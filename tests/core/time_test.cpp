// tipcast/time.hpp: integer nanoseconds, exact decimal text (docs/conventions.md#times: 9 decimals).
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>

#include "tipcast/time.hpp"

using namespace tipcast;

TEST(CoreTime, FormatHasNineDecimals) {
  EXPECT_EQ(format_time(0), "0.000000000");
  EXPECT_EQ(format_time(1), "0.000000001");
  EXPECT_EQ(format_time(12 * kNanosPerSecond + 1), "12.000000001");
  EXPECT_EQ(format_time(-500'000'000), "-0.500000000");
  EXPECT_EQ(format_time(25 * kNanosPerSecond), "25.000000000");
  for (Time t : {Time{0}, Time{7}, Time{-3}, Time{123'456'789'012}, std::numeric_limits<Time>::max(),
                 std::numeric_limits<Time>::min()}) {
    const std::string s = format_time(t);
    const auto dot = s.find('.');
    ASSERT_NE(dot, std::string::npos) << s;
    EXPECT_GE(s.size() - dot - 1, 9u) << s;
  }
}

TEST(CoreTime, FormatExtremesDoNotOverflow) {
  EXPECT_EQ(format_time(std::numeric_limits<Time>::max()), "9223372036.854775807");
  EXPECT_EQ(format_time(std::numeric_limits<Time>::min()), "-9223372036.854775808");
}

TEST(CoreTime, ParseRoundTrip) {
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<Time> dist(-1'000'000 * kNanosPerSecond, 1'000'000 * kNanosPerSecond);
  for (int i = 0; i < 10000; ++i) {
    const Time t = dist(rng);
    const auto back = parse_time(format_time(t));
    ASSERT_TRUE(back.has_value()) << format_time(t);
    ASSERT_EQ(*back, t) << format_time(t);
  }
  for (Time t : {Time{0}, Time{1}, Time{-1}, Time{999'999'999}, Time{-1'000'000'000}}) {
    EXPECT_EQ(parse_time(format_time(t)), t);
  }
}

TEST(CoreTime, ParseAcceptsPlainDecimals) {
  EXPECT_EQ(parse_time("1"), kNanosPerSecond);
  EXPECT_EQ(parse_time("1.5"), 1'500'000'000);
  EXPECT_EQ(parse_time("+2.25"), 2'250'000'000);
  EXPECT_EQ(parse_time("-0.000000001"), -1);
  EXPECT_EQ(parse_time(".5"), 500'000'000);
  EXPECT_EQ(parse_time("0.1"), 100'000'000);  // exact, unlike 0.1 as a double
  // Digits beyond the ninth are rounded, not truncated.
  EXPECT_EQ(parse_time("0.0000000014"), 1);
  EXPECT_EQ(parse_time("0.0000000015"), 2);
  EXPECT_EQ(parse_time("0.00000000149999"), 1);
}

TEST(CoreTime, ParseRejectsBadText) {
  for (const char* bad : {"", "-", "+", ".", "abc", "1.2.3", "1e3", "1,5", " 1", "1 ", "0x10", "1.5s", "--1", "nan",
                          "inf", "99999999999"}) {
    EXPECT_FALSE(parse_time(bad).has_value()) << "'" << bad << "'";
  }
}

TEST(CoreTime, SecondsConversionRoundsToNearest) {
  EXPECT_EQ(seconds_to_time(1.5), 1'500'000'000);
  EXPECT_EQ(seconds_to_time(0.1), 100'000'000);
  EXPECT_EQ(seconds_to_time(-0.25), -250'000'000);
  EXPECT_EQ(seconds_to_time(1e-9), 1);
  EXPECT_EQ(seconds_to_time(0.4e-9), 0);
  EXPECT_DOUBLE_EQ(time_to_seconds(2'500'000'000), 2.5);
  static_assert(time_to_seconds(kNanosPerSecond) == 1.0);
}
