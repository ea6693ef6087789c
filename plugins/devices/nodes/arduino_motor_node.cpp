// devices.arduino_motor: the rig's Arduino motor and encoder link (thesis Appendix E.1,
// encoder decoding as Appendix D.10, supply voltage of section 5.6.2).
//
//   voltage (scalar, optional) --> [devices.arduino_motor] --> encoder (count)  decoded count, per line
//                                  serial port (Boost.Asio)  --> voltage (scalar) motor voltage applied, per line
//
// The node speaks the E.1 firmware's protocol (see tipcast/devices/arduino_protocol.hpp):
// the requested voltage (the latest `voltage` input, or the runtime parameter `voltage`,
// whichever changed last) becomes the speed digit whose PWM voltage, supply * (d*28+3)/255,
// is nearest, and its sign the direction ('c' for positive when `forward` is c, else 'a').
// The firmware runs the motor for one burst of `burst_samples` encoder lines per digit and
// reads no command meanwhile, so the node sends the next digit shortly before a burst ends
// (it waits in the board's buffer): the motor keeps running, and a new request takes
// effect when the running burst ends, up to 10.4 s later at 9600 baud (a limit of the
// firmware). With `keep_streaming` the node sends '0' bursts while the request is 0, so the
// encoder is still read at rest (PWM 3/255: 0.071 V, below the motor's breakaway).
//
// Outputs, for every "encA,encB" line: `encoder`, the X2 (D.10) or X4 count, and `voltage`,
// the signed voltage the firmware applies during that line (0 after a burst ends with no
// successor). `t` is the line's arrival on the host clock, corrected for the bytes that
// followed it in the same read at the line's baud rate, never before the previous line.
//
// Faults: a missing device, a permission error or a pulled cable is an event on
// runtime/events with the reason, counted, and the port is reopened with backoff. After
// (re)connecting the node waits `startup_delay` (opening the port resets an Uno; its boot
// loader eats bytes for about 1.5 s) and, if the board is already streaming a burst it was
// not given by this node, waits for that burst to end before commanding. Lines that are
// not "0|1,0|1" are counted (node `dropped`) and reported; two lines whose levels both
// changed (a skipped quadrature state) count nothing and are reported. A commanded burst
// that does not start within `idle_timeout` is commanded again.
//
// Device I/O runs on the serial link's thread; process() only exchanges with it and never
// waits. Needs the realtime clock.
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>

#include "tipcast/devices/arduino_protocol.hpp"
#include "tipcast/devices/device_thread.hpp"
#include "tipcast/devices/serial_link.hpp"
#include "tipcast/node.hpp"
#include "tipcast/plugin.hpp"

#include "reconnect_params.hpp"

namespace tipcast::devices {

KindDescriptor arduino_motor_kind();

namespace {

struct Command {
  int digit = 0;
  char dir = 'c';
  bool operator==(const Command&) const = default;
};

struct ArduinoSettings {
  SerialLinkOptions link;
  double supply = 6.03;
  char forward = 'c';
  Decoding decoding = Decoding::x2;
  std::int64_t burst_samples = 2000;
  std::int64_t send_ahead = 20;
  bool keep_streaming = true;
  double startup_delay_s = 2.0;
  double idle_timeout_s = 0.5;
};

/// One decoded line (or the end of a burst) handed to the node.
struct EncoderSample {
  SteadyClock::time_point arrival;
  std::int64_t count = 0;
  std::optional<double> voltage;  ///< applied voltage; nothing while unknown
  bool end_of_burst = false;      ///< no line: the motor stopped after the previous one
};

/// The E.1 protocol on the serial link's thread: every member but the constructor and
/// request() is used on that thread only.
class ArduinoDriver {
 public:
  ArduinoDriver(ArduinoSettings s, Handoff<EncoderSample>& samples, Handoff<DeviceNote>& events)
      : s_(std::move(s)), samples_(samples), events_(events), decoder_(s_.decoding) {
    link_ = std::make_unique<SerialLink>(
        s_.link, SerialLink::Handlers{[this](std::span<const std::uint8_t> bytes, SteadyClock::time_point at) { on_data(bytes, at); },
                                      [this](LinkStatus st, const std::string& text) { on_status(st, text); }});
  }
  ~ArduinoDriver() { link_->stop(); }

  void start() {
    link_->start();
    tick();
  }
  /// Any thread: the command wanted from now on.
  void request(Command c) {
    link_->post([this, c] {
      desired_ = c;
      maybe_send();
    });
  }

  std::uint64_t garbage() const { return garbage_.load(); }
  std::uint64_t skipped() const { return skipped_.load(); }
  std::uint64_t lines() const { return lines_.load(); }
  std::uint64_t resent() const { return resent_.load(); }
  const SerialLinkCounters& link_counters() const { return link_->counters(); }

 private:
  double volts(const Command& c) const {
    const double v = arduino_digit_voltage(c.digit, s_.supply);
    return c.dir == s_.forward ? v : -v;
  }

  void on_status(LinkStatus st, const std::string& text) {
    events_.push(DeviceNote{st == LinkStatus::connected ? DeviceNote::Kind::opened : DeviceNote::Kind::warning, text});
    if (st == LinkStatus::connected) {
      connected_at_ = SteadyClock::now();
      ready_ = false;
      foreign_ = false;
      burst_.reset();
      outstanding_.reset();
      lines_in_.reset();
      last_line_ = {};
      board_dir_ = 'c';  // the firmware's state after reset; sent explicitly with every first command
      dir_known_ = false;
      decoder_.resync();
    } else if (st == LinkStatus::disconnected) {
      if (burst_) samples_.push(EncoderSample{SteadyClock::now(), decoder_.count(), std::nullopt, true});
      burst_.reset();
      outstanding_.reset();
    }
  }

  void on_data(std::span<const std::uint8_t> bytes, SteadyClock::time_point arrival) {
    const double byte_s = 10.0 / static_cast<double>(s_.link.baud);
    lines_in_.feed(bytes, [&](std::string_view line, bool overlong, std::size_t i) {
      auto at = arrival - std::chrono::duration_cast<SteadyClock::duration>(
                              std::chrono::duration<double>(byte_s * static_cast<double>(bytes.size() - 1 - i)));
      at = std::max(at, last_line_);
      on_line(at, line, overlong);
    });
  }

  void on_line(SteadyClock::time_point at, std::string_view line, bool overlong) {
    last_line_ = at;
    lines_.fetch_add(1);
    if (!ready_) foreign_ = true;
    // Every line the firmware printed belongs to a burst, garbled or not.
    if (!burst_) {
      if (outstanding_) {
        burst_ = Burst{outstanding_->command, true, 0};
        outstanding_.reset();
      } else {
        burst_ = Burst{Command{}, false, 0};  // a burst this node did not command
      }
    }
    ++burst_->lines;
    const std::optional<double> v = burst_->known ? std::optional<double>(volts(burst_->command)) : std::nullopt;
    const auto levels = overlong ? std::nullopt : parse_encoder_line(line);
    if (!levels) {
      garbage_.fetch_add(1);
      std::string shown(line.substr(0, 24));
      for (char& ch : shown) {
        if (static_cast<unsigned char>(ch) < 32 || static_cast<unsigned char>(ch) > 126) ch = '?';
      }
      events_.push(DeviceNote{DeviceNote::Kind::warning, "garbage line from the Arduino, skipped; it read \"" + shown + "\""});
    } else {
      if (decoder_.feed(*levels) == QuadratureDecoder::Step::skipped) {
        skipped_.fetch_add(1);
        events_.push(DeviceNote{DeviceNote::Kind::warning,
                                "encoder state skipped (A and B changed between two lines: the wheel turned faster than "
                                "the line rate can follow); count unchanged"});
      }
      samples_.push(EncoderSample{at, decoder_.count(), v, false});
    }
    if (burst_->lines >= s_.burst_samples) {
      burst_.reset();  // the firmware's analogWrite(motorPin, 0) follows this line
      if (!outstanding_) samples_.push(EncoderSample{at, decoder_.count(), 0.0, true});
    }
    maybe_send();
  }

  /// Sends the wanted command when the firmware can take it.
  void maybe_send() {
    if (!link_->connected()) return;
    const auto now = SteadyClock::now();
    if (!ready_) {
      if (seconds(now - connected_at_) < s_.startup_delay_s) return;
      // Lines before any command: a burst from before this connection; let it end.
      if (foreign_ && seconds(now - last_line_) < s_.idle_timeout_s) return;
      ready_ = true;
      burst_.reset();
    }
    if (outstanding_) return;
    const bool run = desired_.digit > 0 || s_.keep_streaming;
    if (!run) return;
    if (burst_ && burst_->lines < s_.burst_samples - s_.send_ahead) return;  // too early to queue the next
    std::string bytes;
    if (!dir_known_ || desired_.dir != board_dir_) bytes.push_back(desired_.dir);
    bytes.push_back(static_cast<char>('0' + desired_.digit));
    board_dir_ = desired_.dir;
    dir_known_ = true;
    outstanding_ = Outstanding{desired_, now};
    link_->write(std::move(bytes));
  }

  /// Every 20 ms: a burst that stopped early, a command that was not answered.
  void tick() {
    link_->post_after(0.02, [this] {
      const auto now = SteadyClock::now();
      if (link_->connected() && ready_) {
        const bool silent = seconds(now - last_line_) > s_.idle_timeout_s;
        if (burst_ && silent) {
          events_.push(DeviceNote{DeviceNote::Kind::warning, "the Arduino stopped printing " + std::to_string(burst_->lines) +
                                                                  " lines into a burst of " + std::to_string(s_.burst_samples) +
                                                                  "; taking the motor as stopped"});
          samples_.push(EncoderSample{now, decoder_.count(), 0.0, true});
          burst_.reset();
        }
        if (outstanding_ && !burst_ && seconds(now - outstanding_->sent) > s_.idle_timeout_s && silent) {
          resent_.fetch_add(1);
          events_.push(DeviceNote{DeviceNote::Kind::warning,
                                  "no encoder lines after command '" +
                                      std::string(1, static_cast<char>('0' + outstanding_->command.digit)) +
                                      "'; sending it again"});
          outstanding_.reset();
          dir_known_ = false;
        }
      }
      maybe_send();
      tick();
    });
  }

  static double seconds(SteadyClock::duration d) { return std::chrono::duration<double>(d).count(); }

  struct Burst {
    Command command;
    bool known = false;
    std::int64_t lines = 0;
  };
  struct Outstanding {
    Command command;
    SteadyClock::time_point sent;
  };

  ArduinoSettings s_;
  Handoff<EncoderSample>& samples_;
  Handoff<DeviceNote>& events_;
  QuadratureDecoder decoder_;
  std::unique_ptr<SerialLink> link_;
  Command desired_{};
  std::optional<Burst> burst_;
  std::optional<Outstanding> outstanding_;
  char board_dir_ = 'c';
  bool dir_known_ = false;
  bool ready_ = false, foreign_ = false;
  SteadyClock::time_point connected_at_{}, last_line_{};
  LineSplitter lines_in_{64};
  std::atomic<std::uint64_t> garbage_{0}, skipped_{0}, lines_{0}, resent_{0};
};

class ArduinoMotorNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    spec.device();
    voltage_in_ = spec.input("voltage", MessageType::scalar)
                      .optional()
                      .describe("requested motor voltage, V (sign: direction); overrides the parameter when it arrives");
    encoder_out_ = spec.output("encoder", MessageType::count, "driving wheel's encoder count (X2 or X4), one per line");
    voltage_out_ = spec.output("voltage", MessageType::scalar, "motor voltage the firmware applies, V, one per line");
    spec.param(device_, "device", "/dev/ttyACM0", "serial device of the Arduino (a /dev/serial/by-id/ link survives replugging)");
    spec.param(baud_, "baud", std::int64_t{9600}, "baud rate (the E.1 firmware: 9600)").range(50, 4000000);
    spec.param(voltage_, "voltage", 0.0, "requested motor voltage when no input drives it (sign: direction)")
        .unit("V").range(-60, 60).runtime();
    spec.param(supply_, "supply", 6.03, "motor driver (MD10C) supply voltage, section 5.6.2").unit("V").range(0.1, 60);
    spec.param(forward_, "forward", "c", "direction command for positive voltage: c (clockwise, the firmware's reset state) or a")
        .choices({"c", "a"});
    spec.param(decoding_, "decoding", "x2", "quadrature decoding: x2 (edges of A, Appendix D.10) or x4").choices({"x2", "x4"});
    spec.param(burst_samples_, "burst_samples", std::int64_t{2000}, "encoder lines the firmware prints per speed command")
        .range(1, 100000000);
    spec.param(send_ahead_, "send_ahead", std::int64_t{20}, "lines before a burst's end at which the next command is sent")
        .range(0, 100000000);
    spec.param(keep_streaming_, "keep_streaming", true, "send '0' bursts while the request is 0, so the encoder is read at rest");
    spec.param(startup_delay_, "startup_delay", 2.0, "wait after opening the port before the first command (the Uno resets)")
        .unit("s").range(0, 60);
    spec.param(idle_timeout_, "idle_timeout", 0.5, "silence that ends a burst early or repeats an unanswered command")
        .unit("s").range(0.01, 60);
    reconnect_.declare(spec, "lost port");
    spec.param(status_period_, "status_period", 5.0, "period of the counters event while they change (0: never)")
        .unit("s").range(0, 3600);
  }

  void configure(ConfigureContext&) override {
    reconnect_.check();
    if (send_ahead_ >= burst_samples_) throw ConfigError("send_ahead must be below burst_samples", "send_ahead");
  }

  void process(Context& ctx) override {
    clock_.observe(ctx.now(), "devices.arduino_motor");
    if (!driver_) start(ctx);
    if (ctx.is(voltage_in_)) request(ctx.input().as<Scalar>().value);
    reporter_.say(ctx, events_.take());
    gate_.publish(ctx, samples_, [&](const EncoderSample& s) { return clock_.to_run(s.arrival); },
                  [&](const EncoderSample& s) {
                    const Time t = std::clamp(clock_.to_run(s.arrival), last_t_, ctx.now());
                    last_t_ = t;
                    if (!s.end_of_burst) ctx.publish(encoder_out_, t, Count{s.count});
                    if (s.voltage) ctx.publish(voltage_out_, t, Scalar{*s.voltage});
                  });
    if (const auto g = driver_->garbage(); g > counted_garbage_) {
      ctx.count_drop(g - counted_garbage_);
      counted_garbage_ = g;
    }
    if (const auto d = samples_.dropped() + events_.dropped(); d > counted_overflow_) {
      ctx.count_drop(d - counted_overflow_);
      counted_overflow_ = d;
    }
    report_status(ctx);
    if (!ctx.has_input()) heartbeat(ctx);
  }

  void on_parameter_changed(std::string_view name) override {
    if (name == "voltage" && driver_) request(voltage_);
  }

  void finish(Context& ctx) override {
    driver_.reset();
    reporter_.say(ctx, events_.take());
  }

 private:
  void start(Context& ctx) {
    ArduinoSettings s;
    s.link = SerialLinkOptions{device_, static_cast<unsigned>(baud_.get()), reconnect_.min, reconnect_.max};
    s.supply = supply_;
    s.forward = forward_.get()[0];
    s.decoding = decoding_.get() == "x4" ? Decoding::x4 : Decoding::x2;
    s.burst_samples = burst_samples_;
    s.send_ahead = send_ahead_;
    s.keep_streaming = keep_streaming_;
    s.startup_delay_s = startup_delay_;
    s.idle_timeout_s = idle_timeout_;
    const auto waker = ctx.waker();
    samples_.set_waker(waker);
    events_.set_waker(waker);
    driver_ = std::make_unique<ArduinoDriver>(std::move(s), samples_, events_);
    driver_->start();
    request(voltage_);
    next_status_ = ctx.now() + seconds_to_time(status_period_);
  }

  void request(double volts) {
    Command c;
    c.digit = arduino_digit_for(volts, supply_);
    const char backward = forward_.get()[0] == 'c' ? 'a' : 'c';
    c.dir = volts < 0 ? backward : forward_.get()[0];
    if (c != last_request_ || !requested_) driver_->request(c);
    last_request_ = c;
    requested_ = true;
  }

  void report_status(Context& ctx) {
    if (status_period_ <= 0 || ctx.now() < next_status_) return;
    next_status_ = ctx.now() + seconds_to_time(status_period_);
    const auto& l = driver_->link_counters();
    std::string text = "lines " + std::to_string(driver_->lines()) + ", garbage " + std::to_string(driver_->garbage()) +
                       ", skipped states " + std::to_string(driver_->skipped()) + ", commands repeated " +
                       std::to_string(driver_->resent()) + ", connects " + std::to_string(l.connects.load()) +
                       ", open failures " + std::to_string(l.open_failures.load()) + ", disconnects " +
                       std::to_string(l.disconnects.load());
    if (text != last_status_) ctx.event("status: " + text);
    last_status_ = text;
  }

  void heartbeat(Context& ctx) {
    // Keeps the run alive and the status current; the data itself comes through the waker,
    // whose wake-ups must not start heartbeats of their own.
    if (ctx.now() < next_heartbeat_) return;
    next_heartbeat_ = ctx.now() + kNanosPerSecond / 10;
    if (next_heartbeat_ <= ctx.end_time()) ctx.wake_at(next_heartbeat_);
  }

  InputPort voltage_in_;
  OutputPort encoder_out_, voltage_out_;
  Param<std::string> device_, forward_, decoding_;
  Param<std::int64_t> baud_, burst_samples_, send_ahead_;
  Param<double> voltage_, supply_, startup_delay_, idle_timeout_, status_period_;
  ReconnectParams reconnect_;
  Param<bool> keep_streaming_;

  Handoff<EncoderSample> samples_;
  ArrivalGate<EncoderSample> gate_;
  Handoff<DeviceNote> events_{4096};
  std::unique_ptr<ArduinoDriver> driver_;
  RunClock clock_;
  DeviceReporter reporter_;
  Time last_t_ = 0;
  Time next_status_ = 0;
  Time next_heartbeat_ = 0;
  std::string last_status_;
  Command last_request_{};
  bool requested_ = false;
  std::uint64_t counted_garbage_ = 0, counted_overflow_ = 0;
};

}  // namespace

KindDescriptor arduino_motor_kind() {
  return kind<ArduinoMotorNode>("devices.arduino_motor",
                                "the rig's Arduino (thesis E.1) over a serial port: speed/direction commands, decoded encoder");
}

}  // namespace tipcast::devices
