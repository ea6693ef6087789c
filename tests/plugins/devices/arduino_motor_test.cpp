// devices.arduino_motor against an emulated Appendix E.1 Arduino behind a pseudo-terminal:
// commands reach the board, encoder levels decode exactly (X2 and X4) through forward,
// reverse and direction changes, and garbage, a missing device and a pulled cable are
// reported, counted and survived. Timing only bounds the waits (the run's duration is
// the timeout); what is checked is exact.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "devices_harness.hpp"
#include "emulators.hpp"
#include "test_support.hpp"
#include "tipcast/devices/arduino_protocol.hpp"

namespace {

using devices_test::EmulatedArduino;
using devices_test::LiveRun;
using devices_test::PrintedLine;
using devices_test::Seen;
using tipcast::Count;
using tipcast::Runtime;
using tipcast::Scalar;

constexpr double kSupply = 6.03;

std::string pipeline(const std::string& device, const std::string& decoding, double voltage, int burst,
                     double duration = 60) {
  return "name: arduino_test\nclock: realtime\nduration: " + std::to_string(duration) +
         "\nnodes:\n"
         "  motor:\n"
         "    kind: devices.arduino_motor\n"
         "    params: {device: \"" + device + "\", decoding: " + decoding + ", voltage: " + std::to_string(voltage) +
         ", burst_samples: " + std::to_string(burst) +
         ", send_ahead: 5, startup_delay: 0, idle_timeout: 0.5, reconnect_min: 0.05, reconnect_max: 0.2,"
         " keep_streaming: false, status_period: 0.2}\n";
}

double expected_volts(const PrintedLine& l) {
  const double v = tipcast::devices::arduino_digit_voltage(l.digit, kSupply);
  return l.dir == 'c' ? v : -v;
}

/// Waits until the node has published one encoder message per good line the board printed.
bool all_lines_arrived(const EmulatedArduino& board, const Seen& seen, const std::atomic<bool>& cancel) {
  return devices_test::wait_for(
      [&] {
        if (!board.done()) return false;
        std::size_t good = 0;
        for (const auto& l : board.lines()) good += l.garbage ? 0 : 1;
        return seen.count("motor/encoder") == good;
      },
      cancel);
}

void expect_lines_match(const std::vector<PrintedLine>& printed, const Seen& seen) {
  const auto encoder = seen.topic("motor/encoder");
  const auto voltage = seen.topic("motor/voltage");
  std::vector<const PrintedLine*> good;
  for (const auto& l : printed) {
    if (!l.garbage) good.push_back(&l);
  }
  ASSERT_EQ(encoder.size(), good.size());
  // Voltage messages: one per good line, plus the 0 V that ends a burst with no successor.
  std::size_t v = 0;
  for (std::size_t i = 0; i < good.size(); ++i) {
    while (v < voltage.size() && voltage[v].as<Scalar>().value == 0.0 && expected_volts(*good[i]) != 0.0) ++v;
    ASSERT_LT(v, voltage.size());
    EXPECT_DOUBLE_EQ(voltage[v].as<Scalar>().value, expected_volts(*good[i])) << "line " << i;
    ++v;
  }
  for (std::size_t i = 1; i < encoder.size(); ++i) EXPECT_GE(encoder[i].t, encoder[i - 1].t);
}

TEST(DevicesArduinoProtocol, DigitsVoltagesAndLines) {
  EXPECT_EQ(tipcast::devices::arduino_pwm(0), 3);
  EXPECT_EQ(tipcast::devices::arduino_pwm(9), 255);
  EXPECT_DOUBLE_EQ(tipcast::devices::arduino_digit_voltage(9, kSupply), 6.03);
  EXPECT_NEAR(tipcast::devices::arduino_digit_voltage(4, kSupply), 6.03 * 115 / 255, 1e-12);
  // The thesis's step voltages (section 5.6.2) select digits 1 to 5.
  const double thesis[] = {0.67, 1.34, 2.01, 2.68, 3.35};
  for (int d = 1; d <= 5; ++d) EXPECT_EQ(tipcast::devices::arduino_digit_for(thesis[d - 1], kSupply), d);
  EXPECT_EQ(tipcast::devices::arduino_digit_for(-2.68, kSupply), 4);
  EXPECT_EQ(tipcast::devices::arduino_digit_for(0.0, kSupply), 0);
  EXPECT_EQ(tipcast::devices::arduino_digit_for(100.0, kSupply), 9);
  const auto l = tipcast::devices::parse_encoder_line("1,0\r");
  ASSERT_TRUE(l);
  EXPECT_TRUE(l->a);
  EXPECT_FALSE(l->b);
  EXPECT_FALSE(tipcast::devices::parse_encoder_line("1,2"));
  EXPECT_FALSE(tipcast::devices::parse_encoder_line("10"));
  EXPECT_FALSE(tipcast::devices::parse_encoder_line(""));
  EXPECT_FALSE(tipcast::devices::parse_encoder_line("1,0,1"));
}

TEST(DevicesArduinoProtocol, QuadratureDecodingForwardBackAndSkips) {
  using tipcast::devices::Decoding;
  using tipcast::devices::QuadratureDecoder;
  for (const auto decoding : {Decoding::x2, Decoding::x4}) {
    QuadratureDecoder q(decoding);
    std::int64_t p = 0;
    const auto feed = [&](std::int64_t to) {
      p = to;
      const auto [a, b] = EmulatedArduino::levels(p);
      return q.feed({a != 0, b != 0});
    };
    feed(0);
    for (int i = 1; i <= 10; ++i) feed(i);   // forward 10 states
    for (int i = 9; i >= -7; --i) feed(i);   // back 17
    const std::int64_t x4 = -7, x2 = -3;     // edges(-7) - edges(0) = floor(-6/2) - 0
    EXPECT_EQ(q.count(), decoding == Decoding::x4 ? x4 : x2);
    EXPECT_EQ(feed(-5), QuadratureDecoder::Step::skipped);  // two states at once
    EXPECT_EQ(q.skipped(), 1u);
  }
}

class DevicesArduinoMotor : public ::testing::TestWithParam<std::string> {};

TEST_P(DevicesArduinoMotor, ForwardReverseAndDirectionChangesDecodeExactly) {
  tipcast_test::TempDir dir;
  const auto link = dir / "ttyACM0";
  // Five bursts of 300 lines: forward 3.35 V (digit 5), reverse 2.01 V (3), reverse
  // 2.01 V again, forward 6.03 V (9, one state per line), 0.67 V forward (1); then 0 V,
  // which with keep_streaming off sends nothing more.
  EmulatedArduino board(link, 300, 5, 3000.0);
  board.start();
  LiveRun run;
  devices_test::run_live(pipeline(link.string(), GetParam(), 3.35, 300), run,
                         [&](Runtime& rt, const Seen& seen, const std::atomic<bool>& cancel) {
                           const double plan[] = {-2.01, -2.01, 6.03, 0.67, 0.0};
                           for (int b = 0; b < 5; ++b) {
                             // During burst b+1 ask for the next one; it starts when burst b+1 ends.
                             if (!devices_test::wait_for([&] { return board.lines().size() > static_cast<std::size_t>(300 * b + 50); }, cancel)) return;
                             rt.set_parameter("motor", "voltage", plan[b]);
                           }
                           all_lines_arrived(board, seen, cancel);
                         });
  ASSERT_TRUE(run.result.ok) << run.result.error;
  ASSERT_TRUE(board.done()) << "the board ran " << board.bursts() << " bursts";
  // Commands in order: direction with the first digit, then only on changes.
  EXPECT_EQ(board.commands(), "c5a33c91");
  const auto printed = board.lines();
  ASSERT_EQ(printed.size(), 1500u);
  const auto encoder = run.seen.topic("motor/encoder");
  ASSERT_FALSE(encoder.empty());
  const std::int64_t expected =
      GetParam() == "x4" ? EmulatedArduino::expected_x4(printed) : EmulatedArduino::expected_x2(printed);
  EXPECT_EQ(encoder.back().as<Count>().count, expected);
  // The wheel went forward, back past its start, and forward again.
  std::int64_t lowest = 0;
  for (const auto& m : encoder) lowest = std::min(lowest, m.as<Count>().count);
  EXPECT_LT(lowest, 0);
  // Count after every line, not just the last.
  std::int64_t first_pos = printed.front().position;
  for (std::size_t i = 0; i < printed.size(); i += 37) {
    std::vector<PrintedLine> upto(printed.begin(), printed.begin() + static_cast<std::ptrdiff_t>(i + 1));
    const std::int64_t e = GetParam() == "x4" ? EmulatedArduino::expected_x4(upto) : EmulatedArduino::expected_x2(upto);
    EXPECT_EQ(encoder[i].as<Count>().count, e) << "line " << i << " from position " << first_pos;
  }
  expect_lines_match(printed, run.seen);
  // After the last burst nothing follows: its end is announced as 0 V.
  const auto voltage = run.seen.topic("motor/voltage");
  ASSERT_FALSE(voltage.empty());
  EXPECT_EQ(voltage.back().as<Scalar>().value, 0.0);
  EXPECT_EQ(run.result.nodes.at(0).dropped, 0u);
}

INSTANTIATE_TEST_SUITE_P(Decodings, DevicesArduinoMotor, ::testing::Values("x2", "x4"));

TEST(DevicesArduinoMotorFaults, MissingDeviceGarbageAndPulledCable) {
  tipcast_test::TempDir dir;
  const auto link = dir / "ttyACM0";
  // Bursts of 200 lines at digit 4 (one state every 6 lines); three garbage lines; the
  // cable is pulled after burst 2 for 0.4 s.
  EmulatedArduino board(link, 200, 4, 3000.0);
  board.garbage_at(17, "1,2");
  board.garbage_at(90, "\x01\x7f garbage");
  board.garbage_at(450, "");
  board.unplug_after(2, 0.4);
  LiveRun run;
  devices_test::run_live(pipeline(link.string(), "x2", 2.68, 200), run,
                         [&](Runtime&, const Seen& seen, const std::atomic<bool>& cancel) {
                           // The node starts before the board exists: it must report and retry.
                           if (!devices_test::wait_for([&] { return seen.any_event_contains("cannot open"); }, cancel)) return;
                           board.start();
                           // The cable is pulled once every line printed so far has reached the node.
                           if (!devices_test::wait_for([&] { return board.waiting_to_unplug(); }, cancel)) return;
                           devices_test::wait_for(
                               [&] {
                                 std::size_t good = 0;
                                 for (const auto& l : board.lines()) good += l.garbage ? 0 : 1;
                                 return seen.count("motor/encoder") == good;
                               },
                               cancel);
                           board.release_unplug();
                           all_lines_arrived(board, seen, cancel);
                         });
  ASSERT_TRUE(run.result.ok) << run.result.error;
  ASSERT_TRUE(board.done());
  const auto printed = board.lines();
  EXPECT_TRUE(run.seen.any_event_contains("is the device plugged in?"));
  EXPECT_TRUE(run.seen.any_event_contains("garbage line from the Arduino, skipped"));
  EXPECT_TRUE(run.seen.any_event_contains("lost " + link.string()));
  // The device opened (twice): nothing is missing. Its faults went to the console, each
  // reason once, and are counted.
  EXPECT_TRUE(run.result.devices_never_opened.empty());
  EXPECT_TRUE(run.result.nodes.at(0).device_opened);
  std::size_t open_failures = 0, losses = 0, garbage = 0;
  for (const auto& line : run.log) {
    open_failures += line.rfind("motor: cannot open " + link.string(), 0) == 0;
    losses += line.rfind("motor: lost " + link.string(), 0) == 0;
    garbage += line.rfind("motor: garbage line from the Arduino, skipped", 0) == 0;
  }
  EXPECT_GE(open_failures, 1u);
  EXPECT_EQ(losses, 1u);
  EXPECT_GE(garbage, 1u);
  EXPECT_GE(run.result.nodes.at(0).warnings, 3u);
  for (const auto& line : run.log) EXPECT_EQ(line.find("connected to"), std::string::npos) << "an event, not a warning";
  std::size_t connected = 0;
  for (const auto& e : run.seen.events()) connected += e.find("connected to") != std::string::npos ? 1 : 0;
  EXPECT_EQ(connected, 2u);
  // The empty line and the two malformed ones are the node's drops.
  EXPECT_EQ(run.result.nodes.at(0).dropped, 3u);
  const auto encoder = run.seen.topic("motor/encoder");
  ASSERT_FALSE(encoder.empty());
  EXPECT_EQ(encoder.back().as<Count>().count, EmulatedArduino::expected_x2(printed));
  // The board forgets its direction on reset: the node sends it again with the first digit.
  EXPECT_EQ(board.commands(), "c44c44");
  expect_lines_match(printed, run.seen);
}

TEST(DevicesArduinoMotorFaults, NotASerialPortIsSaidAndRetried) {
  LiveRun run;
  devices_test::run_live(pipeline("/dev/null", "x2", 0.0, 10, 5), run,
                         [&](Runtime&, const Seen& seen, const std::atomic<bool>& cancel) {
                           devices_test::wait_for(
                               [&] {
                                 int n = 0;
                                 for (const auto& e : seen.events()) n += e.find("status:") != std::string::npos ? 1 : 0;
                                 return seen.any_event_contains("not a serial port") && n >= 2;
                               },
                               cancel);
                         });
  ASSERT_TRUE(run.result.ok) << run.result.error;
  EXPECT_TRUE(run.seen.any_event_contains("cannot open /dev/null"));
  EXPECT_TRUE(run.seen.any_event_contains("not a serial port"));
  EXPECT_TRUE(run.seen.any_event_contains("retrying in"));
  EXPECT_TRUE(run.seen.topic("motor/encoder").empty());
}

TEST(DevicesArduinoMotorFaults, RefusesTheFastClock) {
  const std::string yaml = pipeline("/dev/null", "x2", 0.0, 10, 100);
  auto graph = devices_test::build(yaml);
  tipcast::RunOptions options;
  options.clock = tipcast::ClockMode::fast;
  options.duration = tipcast::seconds_to_time(100);
  // Before anything starts, as a configuration error at the node's `kind:`.
  const auto diags = tipcast::check_run(graph, options);
  ASSERT_EQ(diags.items().size(), 1u) << diags.str();
  const auto& d = diags.items()[0];
  const auto kind_at = yaml.find("devices.arduino_motor");
  ASSERT_NE(kind_at, std::string::npos);
  const auto line_start = yaml.rfind('\n', kind_at) + 1;
  EXPECT_EQ(d.pos.file, "devices_test.yaml");
  EXPECT_EQ(d.pos.line, 1 + std::count(yaml.begin(), yaml.begin() + static_cast<std::ptrdiff_t>(kind_at), '\n'));
  EXPECT_EQ(d.pos.column, static_cast<int>(kind_at - line_start) + 1);
  EXPECT_NE(d.message.find("node 'motor' (devices.arduino_motor) talks to real hardware and needs the realtime clock"),
            std::string::npos)
      << d.message;
  // The realtime clock is fine.
  options.clock = tipcast::ClockMode::realtime;
  EXPECT_TRUE(tipcast::check_run(graph, options).empty());
  // A caller that did not check is refused by run() itself, before the device is touched.
  options.clock = tipcast::ClockMode::fast;
  tipcast::Runtime runtime(std::move(graph), options);
  const auto result = runtime.run();
  EXPECT_FALSE(result.ok);
  EXPECT_NE(result.error.find("needs the realtime clock"), std::string::npos) << result.error;
  EXPECT_EQ(result.nodes.at(0).wakeups, 0u);
  EXPECT_EQ(result.sim_end, 0);
}

}  // namespace
