// tipcast::odometry::EncoderOdometry and QuadratureDecoder on known count sequences:
// eq. 3.12, D.10's velocity rule, counter wrap, direction changes, X1/X2/X4 decoding and
// bad samples.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "tipcast/odometry/encoder.hpp"

using namespace tipcast::odometry;

namespace {
const double kMetresPerCount = std::numbers::pi * 0.065 / 2248.8;  // 90.8 um
}

TEST(EncoderOdometry, OneRevolutionIsTheWheelsCircumference) {
  EncoderOdometry odo;
  EXPECT_NEAR(odo.metres_per_count(), kMetresPerCount, 1e-15);
  ASSERT_TRUE(odo.add(0.0, 0));
  // 2248.8 counts per revolution: 22488 counts are ten revolutions, 2.042 m (D.10: 0.2042 m per rev).
  const auto r = odo.add(1.0, 22488);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->position, 10 * std::numbers::pi * 0.065, 1e-12);
  EXPECT_EQ(r->counts, 22488);
}

TEST(EncoderOdometry, PositionIsRelativeToTheFirstSample) {
  EncoderOdometry odo;
  EXPECT_DOUBLE_EQ(odo.add(0.0, 5000)->position, 0.0);
  EXPECT_NEAR(odo.add(0.001, 5010)->position, 10 * kMetresPerCount, 1e-15);
}

TEST(EncoderOdometry, ConstantSpeedGivesItsVelocity) {
  // 0.1 m/s sampled at 1 kHz: 1.1 counts per sample, quantised.
  EncoderParams p;
  p.window = 0.02;
  EncoderOdometry odo(p);
  const double v = 0.1;
  double last_v = 0;
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * 1e-3;
    const auto r = odo.add(t, static_cast<std::int64_t>(std::floor(v * t / kMetresPerCount)));
    ASSERT_TRUE(r);
    if (t > 0.05) {
      EXPECT_NEAR(r->velocity, v, 0.006) << t;  // 1 count over the 20 ms window
    }
    last_v = r->velocity;
  }
  EXPECT_NEAR(last_v, v, 0.006);
}

TEST(EncoderOdometry, WithoutAWindowTheVelocityIsD10sChangeOverTimeSinceTheLastChange) {
  EncoderParams p;
  p.window = 0;
  EncoderOdometry odo(p);
  odo.add(0.0, 0);
  EXPECT_NEAR(odo.add(0.010, 2)->velocity, 2 * kMetresPerCount / 0.010, 1e-12);
  EXPECT_NEAR(odo.add(0.020, 2)->velocity, 2 * kMetresPerCount / 0.010, 1e-12);  // held
  EXPECT_NEAR(odo.add(0.025, 3)->velocity, kMetresPerCount / 0.015, 1e-12);
}

TEST(EncoderOdometry, VelocityIsZeroAfterOneSecondWithoutAChange) {
  EncoderOdometry odo;  // zero_after 1 s (D.10)
  odo.add(0.0, 0);
  for (int i = 1; i <= 100; ++i) odo.add(i * 1e-3, i);
  const double moving = odo.add(0.101, 101)->velocity;
  EXPECT_GT(moving, 0.05);
  // Stopped at count 101: held just under a second, 0 from one second after the last change.
  EXPECT_DOUBLE_EQ(odo.add(1.099, 101)->velocity, moving);
  EXPECT_DOUBLE_EQ(odo.add(1.102, 101)->velocity, 0.0);
  EXPECT_DOUBLE_EQ(odo.add(1.5, 101)->velocity, 0.0);
  EXPECT_FALSE(odo.add(1.5, 101));  // the same time again: rejected
  EXPECT_EQ(odo.last_error(), EncoderError::out_of_order);
  EXPECT_NEAR(odo.add(1.6, 101)->position, 101 * kMetresPerCount, 1e-15);
}

TEST(EncoderOdometry, ConfigurableStillTimeChangesWhileRunning) {
  EncoderOdometry odo;
  odo.add(0.0, 0);
  odo.add(0.01, 10);
  odo.set_velocity_timing(0.2, 0.02);
  EXPECT_GT(odo.add(0.2, 10)->velocity, 0.0);
  EXPECT_DOUBLE_EQ(odo.add(0.215, 10)->velocity, 0.0);
  EXPECT_THROW(odo.set_velocity_timing(0.0, 0.02), std::invalid_argument);
}

TEST(EncoderOdometry, DirectionChangesGiveNegativeVelocityAndReturnToTheStart) {
  EncoderParams p;
  p.window = 0.01;
  EncoderOdometry odo(p);
  std::int64_t c = 0;
  std::optional<EncoderReading> r = odo.add(0, c);
  for (int i = 1; i <= 500; ++i) r = odo.add(i * 1e-3, c += 2);   // forward 2 counts/ms
  EXPECT_NEAR(r->velocity, 2 * kMetresPerCount / 1e-3, 1e-9);
  for (int i = 501; i <= 1000; ++i) r = odo.add(i * 1e-3, c -= 2);  // and back
  EXPECT_NEAR(r->velocity, -2 * kMetresPerCount / 1e-3, 1e-9);
  EXPECT_NEAR(r->position, 0.0, 1e-15);
  EncoderParams rev;
  rev.reverse = true;
  EncoderOdometry mirrored(rev);
  mirrored.add(0, 0);
  EXPECT_NEAR(mirrored.add(0.01, -100)->position, 100 * kMetresPerCount, 1e-15);
}

TEST(EncoderOdometry, UnwrapsAWrappingCounterBothWays) {
  EncoderParams p;
  p.counter_bits = 16;
  EncoderOdometry odo(p);
  std::int64_t truth = 0;
  std::int64_t raw = 65530;
  odo.add(0, raw);
  // Forward across the wrap, then backward across it again, 7 counts per sample.
  for (int i = 1; i <= 20; ++i) {
    truth += 7;
    raw = (raw + 7) % 65536;
    const auto r = odo.add(i * 1e-3, raw);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->counts, truth);
  }
  for (int i = 21; i <= 60; ++i) {
    truth -= 7;
    raw = (raw - 7 + 65536) % 65536;
    EXPECT_EQ(odo.add(i * 1e-3, raw)->counts, truth);
  }
  EXPECT_EQ(truth, -140);
  EXPECT_LT(odo.add(0.061, raw)->velocity, 0);
  // A count the 16-bit counter cannot hold is rejected.
  EXPECT_FALSE(odo.add(0.062, 70000));
  EXPECT_EQ(odo.last_error(), EncoderError::out_of_range);
  EXPECT_FALSE(odo.add(0.063, -1));
  EXPECT_EQ(odo.add(0.064, raw)->counts, truth);
}

TEST(EncoderOdometry, RejectsOutOfOrderAndNonFiniteTimes) {
  EncoderOdometry odo;
  odo.add(1.0, 0);
  EXPECT_FALSE(odo.add(0.5, 10));
  EXPECT_EQ(odo.last_error(), EncoderError::out_of_order);
  EXPECT_FALSE(odo.add(std::nan(""), 10));
  EXPECT_EQ(odo.add(1.001, 10)->counts, 10);
}

TEST(EncoderOdometry, RejectsParametersThatCannotWork) {
  EncoderParams p;
  p.counts_per_rev = 0;
  EXPECT_THROW(EncoderOdometry{p}, std::invalid_argument);
  p = {};
  p.zero_after = 0;
  EXPECT_THROW(EncoderOdometry{p}, std::invalid_argument);
  p = {};
  p.counter_bits = 1;
  EXPECT_THROW(EncoderOdometry{p}, std::invalid_argument);
}

TEST(EncoderOdometry, AOneBitCounterIsRefusedByValidate) {
  // In the described range (0 to 62 bits), yet a counter that wraps at every change cannot
  // be unwrapped: validate() refuses it, naming the field.
  EncoderParams p;
  p.counter_bits = 1;
  const auto problem = tipcast::check_fields(p);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->field, "counter_bits");
  for (int bits : {0, 2, 62}) {
    p.counter_bits = bits;
    EXPECT_FALSE(tipcast::check_fields(p)) << bits;
  }
}

namespace {
/// A and B levels for quadrature phase k (A leads B turning forward).
std::pair<bool, bool> channels(int k) {
  static const bool a[4] = {false, true, true, false}, b[4] = {false, false, true, true};
  const int i = ((k % 4) + 4) % 4;
  return {a[i], b[i]};
}
}  // namespace

TEST(QuadratureDecoder, CountsOneTwoOrFourPerCycleInEitherDirection) {
  for (auto [d, per_cycle] : {std::pair{Decoding::x1, 1}, {Decoding::x2, 2}, {Decoding::x4, 4}}) {
    QuadratureDecoder dec(d);
    int k = 0;
    auto [a0, b0] = channels(k);
    dec.add(a0, b0);
    for (int i = 0; i < 40; ++i) {  // 10 cycles forward
      auto [a, b] = channels(++k);
      dec.add(a, b);
    }
    EXPECT_EQ(dec.count(), 10 * per_cycle);
    for (int i = 0; i < 60; ++i) {  // 15 cycles back
      auto [a, b] = channels(--k);
      dec.add(a, b);
    }
    EXPECT_EQ(dec.count(), -5 * per_cycle);
    EXPECT_EQ(dec.illegal_transitions(), 0u);
  }
}

TEST(QuadratureDecoder, JitterOnOneEdgeDoesNotDrift) {
  for (Decoding d : {Decoding::x1, Decoding::x2, Decoding::x4}) {
    QuadratureDecoder dec(d);
    dec.add(false, false);
    for (int i = 0; i < 50; ++i) {  // A chatters across its rising edge
      dec.add(true, false);
      dec.add(false, false);
    }
    EXPECT_EQ(dec.count(), 0);
  }
}

TEST(QuadratureDecoder, BothChannelsChangingIsCountedAsIllegal) {
  QuadratureDecoder dec(Decoding::x4);
  dec.add(false, false);
  dec.add(true, false);
  EXPECT_EQ(dec.count(), 1);
  dec.add(false, true);  // skipped a phase: direction unknown
  EXPECT_EQ(dec.count(), 1);
  EXPECT_EQ(dec.illegal_transitions(), 1u);
  dec.add(false, false);  // from phase 3 forward to 0
  EXPECT_EQ(dec.count(), 2);
}
