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
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/plugin.hpp"

#include "arduino_motor_params.hpp"
#include "device_node.hpp"

namespace tipcast::devices {

KindDescriptor arduino_motor_kind();

namespace {

struct Command {
  int digit = 0;
  char dir = 'c';
  bool operator==(const Command&) const = default;
};

Decoding decoding_of(const std::string& name) { return name == "x4" ? Decoding::x4 : Decoding::x2; }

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
  ArduinoDriver(ArduinoMotorParams s, Handoff<EncoderSample>& samples, Handoff<DeviceNote>& events)
      : s_(std::move(s)), samples_(samples), events_(events), decoder_(decoding_of(s_.decoding)) {
    link_ = std::make_unique<SerialLink>(
        s_.link, s_.reconnect,
        SerialLink::Handlers{[this](std::span<const std::uint8_t> bytes, SteadyClock::time_point at) { on_data(bytes, at); },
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
    return c.dir == s_.forward[0] ? v : -v;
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
      if (seconds(now - connected_at_) < s_.startup_delay) return;
      // Lines before any command: a burst from before this connection; let it end.
      if (foreign_ && seconds(now - last_line_) < s_.idle_timeout) return;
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
        const bool silent = seconds(now - last_line_) > s_.idle_timeout;
        if (burst_ && silent) {
          events_.push(DeviceNote{DeviceNote::Kind::warning, "the Arduino stopped printing " + std::to_string(burst_->lines) +
                                                                  " lines into a burst of " + std::to_string(s_.burst_samples) +
                                                                  "; taking the motor as stopped"});
          samples_.push(EncoderSample{now, decoder_.count(), 0.0, true});
          burst_.reset();
        }
        if (outstanding_ && !burst_ && seconds(now - outstanding_->sent) > s_.idle_timeout && silent) {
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

  ArduinoMotorParams s_;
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

class ArduinoMotorNode final : public DeviceNode<EncoderSample> {
 public:
  ArduinoMotorNode() : DeviceNode("devices.arduino_motor") {}

  void setup(NodeSpec& spec) override {
    spec.source();
    spec.device();
    voltage_in_ = spec.input("voltage", MessageType::scalar)
                      .optional()
                      .describe("requested motor voltage, V (sign: direction); overrides the parameter when it arrives");
    encoder_out_ = spec.output("encoder", MessageType::count, "driving wheel's encoder count (X2 or X4), one per line");
    voltage_out_ = spec.output("voltage", MessageType::scalar, "motor voltage the firmware applies, V, one per line");
    spec.params(params_, "Arduino motor link");
  }

  void on_parameter_changed(std::string_view name) override {
    if (name == "voltage" && driver_) request(params_.voltage);
  }

 private:
  void start_device(Context&) override {
    driver_ = std::make_unique<ArduinoDriver>(params_, items(), events());
    driver_->start();
    request(params_.voltage);
  }
  void stop_device() override { driver_.reset(); }

  void on_input(Context& ctx) override {
    if (ctx.is(voltage_in_)) request(ctx.input().as<Scalar>().value);
  }

  Time arrival(const EncoderSample& s) const override { return clock().to_run(s.arrival); }

  void publish(Context& ctx, const EncoderSample& s) override {
    const Time t = std::clamp(clock().to_run(s.arrival), last_t_, ctx.now());
    last_t_ = t;
    if (!s.end_of_burst) ctx.publish(encoder_out_, t, Count{s.count});
    if (s.voltage) ctx.publish(voltage_out_, t, Scalar{*s.voltage});
  }

  std::uint64_t discarded() const override { return driver_->garbage() + items().dropped() + events().dropped(); }

  double status_period() const override { return params_.status_period; }
  std::string status_text() const override {
    const auto& l = driver_->link_counters();
    return "lines " + std::to_string(driver_->lines()) + ", garbage " + std::to_string(driver_->garbage()) +
           ", skipped states " + std::to_string(driver_->skipped()) + ", commands repeated " +
           std::to_string(driver_->resent()) + ", connects " + std::to_string(l.connects.load()) + ", open failures " +
           std::to_string(l.open_failures.load()) + ", disconnects " + std::to_string(l.disconnects.load());
  }

  void request(double volts) {
    Command c;
    c.digit = arduino_digit_for(volts, params_.supply);
    const char forward = params_.forward[0];
    const char backward = forward == 'c' ? 'a' : 'c';
    c.dir = volts < 0 ? backward : forward;
    if (c != last_request_ || !requested_) driver_->request(c);
    last_request_ = c;
    requested_ = true;
  }

  InputPort voltage_in_;
  OutputPort encoder_out_, voltage_out_;
  ArduinoMotorParams params_;

  std::unique_ptr<ArduinoDriver> driver_;
  Time last_t_ = 0;
  Command last_request_{};
  bool requested_ = false;
};

}  // namespace

KindDescriptor arduino_motor_kind() {
  return kind<ArduinoMotorNode>("devices.arduino_motor",
                                "the rig's Arduino (thesis E.1) over a serial port: speed/direction commands, decoded encoder");
}

}  // namespace tipcast::devices
