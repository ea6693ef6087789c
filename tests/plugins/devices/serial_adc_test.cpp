// devices.serial_adc: the documented frames (binary and text), the stream parser's
// recovery, lost-frame counting and the clock fit on synthetic data (deterministic), then
// the node against an emulated ADC streaming at 11 kHz through a pseudo-terminal.
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <random>
#include <string>

#include "devices_harness.hpp"
#include "emulators.hpp"
#include "test_support.hpp"
#include "tipcast/devices/adc_frame.hpp"
#include "tipcast/devices/clock_mapper.hpp"
#include "tipcast/devices/serial_link.hpp"

namespace {

using namespace tipcast::devices;
using devices_test::EmulatedAdc;
using devices_test::LiveRun;
using devices_test::Seen;

TEST(DevicesAdcFrame, CrcIsCcittFalse) {
  const std::string check = "123456789";
  EXPECT_EQ(crc16_ccitt(std::span(reinterpret_cast<const std::uint8_t*>(check.data()), check.size())), 0x29B1);
}

TEST(DevicesAdcFrame, BinaryLayoutIsTheDocumentedOne) {
  const AdcFrame f{0x1234, 0xA1B2C3D4, {0x0102, 0x0FFF, 0x0800}};
  const auto b = encode_adc_frame(f);
  const std::uint8_t head[] = {0xA5, 0x5A, 0x34, 0x12, 0xD4, 0xC3, 0xB2, 0xA1, 0x02, 0x01, 0xFF, 0x0F, 0x00, 0x08};
  for (int i = 0; i < 14; ++i) EXPECT_EQ(b[i], head[i]) << "byte " << i;
  const std::uint16_t crc = crc16_ccitt(std::span(b).subspan(2, 12));
  EXPECT_EQ(b[14], crc & 0xFF);
  EXPECT_EQ(b[15], crc >> 8);
}

TEST(DevicesAdcFrame, TextFormRoundTripsAndChecksChecksums) {
  const AdcFrame f{65535, 4294967295u, {0, 4095, 65535}};
  const std::string line = format_adc_text(f);
  EXPECT_EQ(line.substr(0, line.find('*')), "65535,4294967295,0,4095,65535");
  const auto back = parse_adc_text(line + "\r");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->seq, f.seq);
  EXPECT_EQ(back->device_us, f.device_us);
  EXPECT_EQ(back->counts, f.counts);
  EXPECT_TRUE(parse_adc_text("1,2,3,4,5"));  // checksum optional
  std::string bad = line;
  bad.back() = bad.back() == '0' ? '1' : '0';
  EXPECT_FALSE(parse_adc_text(bad));
  EXPECT_FALSE(parse_adc_text("1,2,3,4"));
  EXPECT_FALSE(parse_adc_text("1,2,3,4,5,6"));
  EXPECT_FALSE(parse_adc_text("1,2,3,4,70000"));
  EXPECT_FALSE(parse_adc_text("a,2,3,4,5"));
}

TEST(DevicesAdcFrame, ParserRecoversFromGarbageTornAndDamagedFrames) {
  std::vector<std::uint8_t> stream;
  const auto append = [&](const AdcFrame& f, bool damage = false) {
    auto b = encode_adc_frame(f);
    if (damage) b[9] ^= 0x01;
    stream.insert(stream.end(), b.begin(), b.end());
  };
  append({0, 0, {1, 2, 3}});
  stream.insert(stream.end(), {0x00, 0xA5, 0x13, 0xA5});  // garbage, a false sync start
  append({1, 91, {4, 5, 6}}, true);                        // CRC error
  append({2, 182, {7, 8, 9}});
  append({3, 273, {10, 11, 12}});
  AdcStreamParser parser(AdcStreamParser::Format::binary);
  std::vector<AdcFrame> out;
  // Fed in torn pieces of 5 bytes.
  for (std::size_t i = 0; i < stream.size(); i += 5) {
    parser.feed(std::span(stream).subspan(i, std::min<std::size_t>(5, stream.size() - i)), out);
  }
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].counts[2], 3);
  EXPECT_EQ(out[1].seq, 2);
  EXPECT_EQ(out[2].counts[0], 10);
  EXPECT_EQ(parser.counts().frames, 3u);
  EXPECT_EQ(parser.counts().crc_errors, 1u);
  // 4 garbage bytes, then the damaged frame's 15 bytes after its sync.
  EXPECT_EQ(parser.counts().garbage, 4u + 15u);
}

TEST(DevicesAdcFrame, SequenceGapsWrapsAndRestarts) {
  SequenceTracker s;
  EXPECT_EQ(s.feed(65533).kind, SequenceTracker::Kind::first);
  EXPECT_EQ(s.feed(65534).kind, SequenceTracker::Kind::next);
  const auto gap = s.feed(2);  // 65535, 0, 1 lost across the wrap
  EXPECT_EQ(gap.kind, SequenceTracker::Kind::gap);
  EXPECT_EQ(gap.lost, 3u);
  EXPECT_EQ(s.feed(2).kind, SequenceTracker::Kind::duplicate);
  EXPECT_EQ(s.feed(40000).kind, SequenceTracker::Kind::reset);
  EXPECT_EQ(s.lost(), 3u);
  DeviceTimeUnwrapper u;
  EXPECT_EQ(u.feed(4294967000u), 0.0);
  EXPECT_NEAR(u.feed(704u), 1000e-6, 1e-12);  // across the 2^32 wrap
}

TEST(DevicesClockMapper, FitsOffsetAndDriftUnderRandomDelays) {
  // 30 s of an 11 kHz device running 800 ppm fast, delivered in 1 ms USB packets with
  // exponential extra delays (mean 0.4 ms) and a few long stalls.
  ClockMapper m;
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> extra(1.0 / 0.4e-3);
  std::uniform_real_distribution<double> u(0, 1);
  const double drift = 800e-6, host0 = 5000.0;
  double worst_late = 0.0;
  double stall = 0.0;
  for (int k = 0; k < 330000; ++k) {
    const double host_sample = host0 + k / 11000.0;
    const double device = (host_sample - host0) * (1 + drift) + 12.5;
    const double packet_end = host0 + std::ceil((k + 1) / 11.0) * 11.0 / 11000.0;
    if (k % 11 == 0) stall = u(rng) < 0.01 ? 0.02 : extra(rng);
    m.add(device, packet_end + stall);
    if (k > 110000) {
      const double err = m.to_host(device) - host_sample;
      worst_late = std::max(worst_late, std::abs(err));
    }
  }
  EXPECT_NEAR(m.drift(), 1.0 / (1 + drift) - 1, 20e-6);
  // Mapped times sit within the least delay seen (a packet's last frame, 91 us, plus the
  // smallest extra delays) of the true sampling instants.
  EXPECT_LT(worst_late, 0.3e-3);
}

TEST(DevicesClockMapper, BlocksHeldUpEntirelyDoNotBendTheFit) {
  // 20 s at 11 kHz, 0.3 % slow; a third of the 0.25 s blocks (chosen by a seeded draw)
  // have every frame held up by 10-60 ms, as when the host is busy throughout.
  ClockMapper m;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const double drift = -3000e-6;
  bool held = false;
  double hold = 0.0;
  long long block = -1;
  for (int k = 0; k < 220000; ++k) {
    const double host_sample = 100.0 + k / 11000.0;
    const double device = (host_sample - 100.0) * (1 + drift);
    const auto b = static_cast<long long>(std::floor(device / 0.25));
    if (b != block) {
      block = b;
      held = u(rng) < 1.0 / 3.0;
      hold = 0.01 + 0.05 * u(rng);
    }
    m.add(device, host_sample + 100e-6 + (held ? hold : 0.0));
  }
  EXPECT_NEAR(m.drift(), 1.0 / (1 + drift) - 1, 20e-6);
  const double last_device = (219999 / 11000.0) * (1 + drift);
  EXPECT_NEAR(m.to_host(last_device), 100.0 + 219999 / 11000.0 + 100e-6, 0.2e-3);
}

TEST(DevicesClockMapper, NeverMapsAfterTheArrivalSeenInTheCurrentBlock) {
  ClockMapper m(ClockMapper::Options{0.25, 8});
  for (int k = 0; k < 2000; ++k) m.add(k * 1e-3, 100.0 + k * 1e-3 + 0.005);
  m.add(2.0005, 100.0 + 2.0005 + 0.001);  // a faster delivery than any before
  EXPECT_LE(m.to_host(2.0005), 100.0 + 2.0005 + 0.001 + 1e-12);
}

std::string adc_pipeline(const std::string& device, const std::string& format, double duration = 60) {
  return "name: adc_test\nclock: realtime\nduration: " + std::to_string(duration) +
         "\nnodes:\n"
         "  adc:\n"
         "    kind: devices.serial_adc\n"
         "    params: {device: \"" + device + "\", format: " + format +
         ", adc_bits: 12, vref: 3.3, clock_block: 0.1, reconnect_min: 0.05, reconnect_max: 0.2, status_period: 0.5}\n";
}

class DevicesSerialAdc : public ::testing::TestWithParam<std::string> {};

TEST_P(DevicesSerialAdc, DecodesCountsLossesAndCrcErrorsAndMapsTheClock) {
  tipcast_test::TempDir dir;
  const auto link = dir / "ttyACM1";
  EmulatedAdc::Script script;
  script.frames = 33000;  // 3 s at 11 kHz
  script.drift = 2000e-6;  // a ceramic resonator 0.2 % fast
  script.start_us = 4294967295u - 1000000u;  // wraps 1 s in
  script.text = GetParam() == "text";
  script.skip = {100, 101, 102, 5000, 20000};
  script.corrupt = {300, 7000, 7001};
  script.garbage = {1000, 15000};
  EmulatedAdc adc(link, script);
  const std::size_t expected = 33000 - script.skip.size() - script.corrupt.size();
  LiveRun run;
  devices_test::run_live(adc_pipeline(link.string(), GetParam()), run,
                         [&](tipcast::Runtime&, const Seen& seen, const std::atomic<bool>& cancel) {
                           adc.start();
                           devices_test::wait_for([&] { return adc.done() && seen.count("adc/accel") >= expected; }, cancel);
                         });
  ASSERT_TRUE(run.result.ok) << run.result.error;
  const auto accel = run.seen.topic("adc/accel");
  ASSERT_EQ(accel.size(), expected);
  // Every good frame in order, its counts in volts.
  std::vector<int> sent;
  for (int k = 0; k < script.frames; ++k) {
    const bool skipped = std::count(script.skip.begin(), script.skip.end(), k) > 0;
    const bool corrupt = std::count(script.corrupt.begin(), script.corrupt.end(), k) > 0;
    if (!skipped && !corrupt) sent.push_back(k);
  }
  for (std::size_t i = 0; i < accel.size(); i += 97) {
    const auto c = EmulatedAdc::counts_of(sent[i]);
    const auto& v = accel[i].as<tipcast::Vector3>();
    EXPECT_DOUBLE_EQ(v.x, c[0] * 3.3 / 4095);
    EXPECT_DOUBLE_EQ(v.y, c[1] * 3.3 / 4095);
    EXPECT_DOUBLE_EQ(v.z, c[2] * 3.3 / 4095);
  }
  // Lost frames from the sequence: the 5 skipped and the 3 rejected.
  const auto lost = run.seen.topic("adc/lost");
  ASSERT_FALSE(lost.empty());
  EXPECT_EQ(lost.back().as<tipcast::Count>().count, 8);
  // CRC errors and garbage are the node's drops; each kind reported.
  EXPECT_TRUE(run.seen.any_event_contains("wrong CRC"));
  EXPECT_TRUE(run.seen.any_event_contains(script.text ? "garbage lines skipped" : "bytes outside frames skipped"));
  EXPECT_GE(run.result.nodes.at(0).dropped, 3u + 2u);
  // The clock: drift recovered (the fit maps device seconds to host seconds, 1/(1+drift) - 1),
  // and device spacing kept: consecutive frames 1/11000 s of device time apart map to
  // 1/11000/(1+drift) s on the host, not to the packets' bursts.
  const auto drift = run.seen.topic("adc/clock_drift");
  ASSERT_FALSE(drift.empty());
  EXPECT_NEAR(drift.back().as<tipcast::Scalar>().value, 1.0 / 1.002 - 1.0, 300e-6);
  // Over the last 2 s an unestimated 0.2 % drift would be off by 4 ms.
  const std::size_t tail = static_cast<std::size_t>(std::lower_bound(sent.begin(), sent.end(), 11000) - sent.begin());
  const double span = tipcast::time_to_seconds(accel.back().t - accel[tail].t);
  const int frames_between = sent.back() - sent[tail];
  EXPECT_NEAR(span, frames_between / 11000.0, 1e-3);
  for (std::size_t i = 1; i < accel.size(); ++i) ASSERT_GE(accel[i].t, accel[i - 1].t);
  for (const auto& m : accel) ASSERT_LE(m.t, m.t_avail);
  // Mapped sampling instants lie close before arrival once the fit has settled (generous:
  // a loaded machine delays some reads, never all).
  double least_lag = 1.0;
  for (std::size_t i = tail; i < accel.size(); ++i) least_lag = std::min(least_lag, tipcast::time_to_seconds(accel[i].t_avail - accel[i].t));
  EXPECT_LT(least_lag, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Forms, DevicesSerialAdc, ::testing::Values("binary", "text"));

TEST(DevicesSerialAdcFaults, MissingDeviceIsReportedAndRetried) {
  LiveRun run;
  devices_test::run_live(adc_pipeline("/nonexistent/ttyACM9", "binary", 5), run,
                         [&](tipcast::Runtime&, const Seen& seen, const std::atomic<bool>& cancel) {
                           devices_test::wait_for([&] { return seen.any_event_contains("status:"); }, cancel);
                         });
  ASSERT_TRUE(run.result.ok) << run.result.error;
  EXPECT_TRUE(run.seen.any_event_contains("cannot open /nonexistent/ttyACM9"));
  EXPECT_TRUE(run.seen.any_event_contains("is the device plugged in?"));
  EXPECT_TRUE(run.seen.topic("adc/accel").empty());
}

TEST(DevicesSerialAdcFaults, OpenErrorsSayWhatToDo) {
  EXPECT_NE(describe_open_error("/dev/ttyACM0", EACCES, "Permission denied").find("dialout"), std::string::npos);
  EXPECT_NE(describe_open_error("/dev/ttyACM0", EBUSY, "Device or resource busy").find("another program"), std::string::npos);
  EXPECT_NE(describe_open_error("/dev/null", ENOTTY, "Inappropriate ioctl").find("not a serial port"), std::string::npos);
}

}  // namespace
