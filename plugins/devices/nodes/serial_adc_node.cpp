// devices.serial_adc: the tip accelerometer's three axes through a microcontroller ADC
// streaming over USB serial, the low-cost stand-in for the thesis's NI DAQ at 11 kHz
// (sections 3.1.7, 4.1).
//
//   serial port (Boost.Asio) --> [devices.serial_adc] --> accel       (vector3) x, y, z volts, device-timed
//                                                     --> lost        (count)   frames lost so far (from seq)
//                                                     --> clock_drift (scalar)  host s per device s, minus 1
//
// Frames: the binary or text form of tipcast/devices/adc_frame.hpp (sync, seq, device
// time in us, three 16-bit samples, CRC-16). Volts = counts * vref / (2^adc_bits - 1);
// a sample above full scale rejects its frame. Each good frame is published with `t`
// its device time mapped to the host clock by ClockMapper (offset and drift fitted to the
// lower envelope of the arrival times, clock_mapper.hpp), never after its arrival and
// never before the previous frame's `t`, so the samples keep the device's own spacing
// rather than the USB's bursts. `lost` is published whenever frames are found missing
// from the sequence numbers; `clock_drift` whenever the fit is renewed (every
// `clock_block` of device time once two blocks are in).
//
// Faults: CRC errors and garbage bytes or lines are counted (the node's `dropped`) and
// reported on runtime/events, as are a duplicated frame and a restart of the device (the
// sequence jumps by 32768 or more: the clock fit starts over). A missing device, a
// permission error or a pulled cable is an event with the reason, counted, and the port
// is reopened with backoff; after a reconnect the clock fit continues (the device kept
// its clock) unless the device restarted.
//
// Rates: a binary frame is 16 bytes, so 11 kHz needs about 1.8 Mbit/s: a native-USB
// microcontroller (USB CDC ignores the baud rate); a UART bridge at 921600 baud carries
// at most 5.7 kHz. Device I/O and parsing run on the serial link's thread; process()
// never waits. Needs the realtime clock.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "tipcast/devices/adc_frame.hpp"
#include "tipcast/devices/clock_mapper.hpp"
#include "tipcast/devices/device_thread.hpp"
#include "tipcast/devices/serial_link.hpp"
#include "tipcast/node.hpp"
#include "tipcast/plugin.hpp"

#include "reconnect_params.hpp"

namespace tipcast::devices {

KindDescriptor serial_adc_kind();

namespace {

struct AdcSample {
  double host_s = 0.0;     ///< sample instant on the host's steady clock (mapped)
  double arrival_s = 0.0;  ///< when its bytes arrived
  std::array<std::uint16_t, 3> counts{};
  std::uint64_t lost_total = 0;  ///< frames lost so far, when this frame revealed new losses
  bool new_loss = false;
  std::optional<double> drift;   ///< a renewed clock fit
};

struct AdcSettings {
  SerialLinkOptions link;
  AdcStreamParser::Format format = AdcStreamParser::Format::binary;
  ClockMapper::Options clock;
};

/// Parses frames and maps their clock on the serial link's thread.
class AdcDriver {
 public:
  AdcDriver(AdcSettings s, Handoff<AdcSample>& samples, Handoff<DeviceNote>& events)
      : s_(std::move(s)), samples_(samples), events_(events), parser_(s_.format), clock_(s_.clock) {
    link_ = std::make_unique<SerialLink>(
        s_.link, SerialLink::Handlers{[this](std::span<const std::uint8_t> b, SteadyClock::time_point at) { on_data(b, at); },
                                      [this](LinkStatus st, const std::string& text) { on_status(st, text); }});
  }
  ~AdcDriver() { link_->stop(); }
  void start() { link_->start(); }

  std::uint64_t frames() const { return frames_.load(); }
  std::uint64_t crc_errors() const { return crc_errors_.load(); }
  std::uint64_t garbage() const { return garbage_.load(); }
  std::uint64_t lost() const { return lost_.load(); }
  std::uint64_t duplicates() const { return duplicates_.load(); }
  std::uint64_t restarts() const { return restarts_.load(); }
  const SerialLinkCounters& link_counters() const { return link_->counters(); }

 private:
  void on_status(LinkStatus st, const std::string& text) {
    events_.push(DeviceNote{st == LinkStatus::connected ? DeviceNote::Kind::opened : DeviceNote::Kind::warning, text});
    if (st == LinkStatus::connected) parser_.reset();
  }

  void on_data(std::span<const std::uint8_t> bytes, SteadyClock::time_point arrival) {
    const double arrival_s = steady_seconds(arrival);
    frames_buf_.clear();
    const AdcParseCounts before = parser_.counts();
    parser_.feed(bytes, frames_buf_);
    const AdcParseCounts& after = parser_.counts();
    if (after.crc_errors > before.crc_errors) {
      crc_errors_.fetch_add(after.crc_errors - before.crc_errors);
      events_.push(DeviceNote{DeviceNote::Kind::warning,
                              "frame with a wrong CRC rejected; " + std::to_string(after.crc_errors) + " so far"});
    }
    if (after.garbage > before.garbage) {
      garbage_.fetch_add(after.garbage - before.garbage);
      events_.push(DeviceNote{DeviceNote::Kind::warning,
                              std::string(s_.format == AdcStreamParser::Format::binary ? "bytes outside frames skipped"
                                                                                       : "garbage lines skipped") +
                                  "; " + std::to_string(after.garbage) + " so far"});
    }
    for (const AdcFrame& f : frames_buf_) on_frame(f, arrival_s);
  }

  void on_frame(const AdcFrame& f, double arrival_s) {
    const auto seq = sequence_.feed(f.seq);
    AdcSample out;
    if (seq.kind == SequenceTracker::Kind::duplicate) {
      duplicates_.fetch_add(1);
      events_.push(DeviceNote{DeviceNote::Kind::warning, "duplicated frame (same sequence number) dropped"});
      return;
    }
    if (seq.kind == SequenceTracker::Kind::reset) {
      restarts_.fetch_add(1);
      events_.push(DeviceNote{DeviceNote::Kind::warning, "sequence number jumped: the device restarted; clock fit starts over"});
      device_time_.reset();
      clock_.reset();
    }
    if (seq.kind == SequenceTracker::Kind::gap) {
      lost_.fetch_add(seq.lost);
      out.new_loss = true;
      out.lost_total = sequence_.lost();
    }
    const double device_s = device_time_.feed(f.device_us);
    const std::size_t blocks = clock_.fitted_blocks();
    clock_.add(device_s, arrival_s);
    if (clock_.fitted_blocks() != blocks && clock_.has_drift()) out.drift = clock_.drift();
    frames_.fetch_add(1);
    out.host_s = std::min(clock_.to_host(device_s), arrival_s);
    out.arrival_s = arrival_s;
    out.counts = f.counts;
    samples_.push(out);
  }

  AdcSettings s_;
  Handoff<AdcSample>& samples_;
  Handoff<DeviceNote>& events_;
  AdcStreamParser parser_;
  std::vector<AdcFrame> frames_buf_;
  SequenceTracker sequence_;
  DeviceTimeUnwrapper device_time_;
  ClockMapper clock_;
  std::unique_ptr<SerialLink> link_;
  std::atomic<std::uint64_t> frames_{0}, crc_errors_{0}, garbage_{0}, lost_{0}, duplicates_{0}, restarts_{0};
};

class SerialAdcNode final : public Node {
 public:
  void setup(NodeSpec& spec) override {
    spec.source();
    spec.device();
    accel_out_ = spec.output("accel", MessageType::vector3, "ADC channels 0, 1, 2 (accelerometer x, y, z) in volts, device-timed");
    lost_out_ = spec.output("lost", MessageType::count, "frames lost so far, from the sequence numbers");
    drift_out_ = spec.output("clock_drift", MessageType::scalar,
                             "fitted host seconds per device second minus 1 (negative: the device clock runs fast)");
    spec.param(device_, "device", "/dev/ttyACM1", "serial device of the ADC");
    spec.param(baud_, "baud", std::int64_t{921600}, "baud rate (ignored by USB CDC devices)").range(50, 20000000);
    spec.param(format_, "format", "binary", "frame form: binary (16-byte frames) or text (one line per frame)")
        .choices({"binary", "text"});
    spec.param(adc_bits_, "adc_bits", std::int64_t{12}, "ADC resolution; full scale is 2^adc_bits - 1 counts").range(1, 16);
    spec.param(vref_, "vref", 3.3, "ADC reference: the voltage of full scale").unit("V").range(1e-3, 100);
    spec.param(rate_, "rate", 11000.0, "nominal frame rate (sizes the hand-over queue)").unit("Hz").range(1, 1e6);
    spec.param(clock_block_, "clock_block", 0.25, "device time per block of the clock fit").unit("s").range(1e-3, 60);
    spec.param(clock_blocks_, "clock_blocks", std::int64_t{240}, "blocks the clock fit spans").range(2, 100000);
    reconnect_.declare(spec, "lost port");
    spec.param(status_period_, "status_period", 5.0, "period of the counters event while they change (0: never)")
        .unit("s").range(0, 3600);
  }

  void configure(ConfigureContext&) override {
    reconnect_.check();
  }

  void process(Context& ctx) override {
    clock_.observe(ctx.now(), "devices.serial_adc");
    if (!driver_) start(ctx);
    reporter_.say(ctx, events_.take());
    const double full_scale = std::ldexp(1.0, static_cast<int>(adc_bits_.get())) - 1.0;
    gate_.publish(ctx, samples_, [&](const AdcSample& s) { return clock_.to_run_seconds(s.arrival_s); },
                  [&](const AdcSample& s) {
                    const Time arrived = std::clamp(clock_.to_run_seconds(s.arrival_s), Time{0}, ctx.now());
                    if (s.new_loss) ctx.publish(lost_out_, arrived, Count{static_cast<std::int64_t>(s.lost_total)});
                    if (s.drift) ctx.publish(drift_out_, arrived, Scalar{*s.drift});
                    if (std::any_of(s.counts.begin(), s.counts.end(), [&](std::uint16_t c) { return c > full_scale; })) {
                      ctx.count_drop();
                      reporter_.say(ctx, DeviceNote::Kind::warning,
                                    "sample above the " + std::to_string(adc_bits_.get()) + "-bit full scale, frame dropped");
                      return;
                    }
                    const Time t = std::clamp(clock_.to_run_seconds(s.host_s), last_t_, ctx.now());
                    last_t_ = t;
                    const double k = vref_ / full_scale;
                    ctx.publish(accel_out_, t, Vector3{s.counts[0] * k, s.counts[1] * k, s.counts[2] * k});
                  });
    const std::uint64_t rejected = driver_->crc_errors() + driver_->garbage() + driver_->duplicates() + samples_.dropped();
    if (rejected > counted_) {
      ctx.count_drop(rejected - counted_);
      counted_ = rejected;
    }
    report_status(ctx);
    if (ctx.now() >= next_heartbeat_) {
      next_heartbeat_ = ctx.now() + kNanosPerSecond / 10;
      if (next_heartbeat_ <= ctx.end_time()) ctx.wake_at(next_heartbeat_);
    }
  }

  void finish(Context& ctx) override {
    driver_.reset();
    reporter_.say(ctx, events_.take());
  }

 private:
  void start(Context& ctx) {
    AdcSettings s;
    s.link = SerialLinkOptions{device_, static_cast<unsigned>(baud_.get()), reconnect_.min, reconnect_.max};
    s.format = format_.get() == "text" ? AdcStreamParser::Format::text : AdcStreamParser::Format::binary;
    s.clock = ClockMapper::Options{clock_block_, static_cast<std::size_t>(clock_blocks_.get())};
    // Ten seconds of frames may wait for the node before the oldest are dropped.
    samples_.set_capacity(static_cast<std::size_t>(std::max(1024.0, 10.0 * rate_)));
    const auto waker = ctx.waker();
    samples_.set_waker(waker);
    events_.set_waker(waker);
    driver_ = std::make_unique<AdcDriver>(std::move(s), samples_, events_);
    driver_->start();
    next_status_ = ctx.now() + seconds_to_time(status_period_);
  }

  void report_status(Context& ctx) {
    if (status_period_ <= 0 || ctx.now() < next_status_) return;
    next_status_ = ctx.now() + seconds_to_time(status_period_);
    const auto& l = driver_->link_counters();
    const std::string text = "frames " + std::to_string(driver_->frames()) + ", lost " + std::to_string(driver_->lost()) +
                             ", crc errors " + std::to_string(driver_->crc_errors()) + ", garbage " +
                             std::to_string(driver_->garbage()) + ", duplicates " + std::to_string(driver_->duplicates()) +
                             ", restarts " + std::to_string(driver_->restarts()) + ", connects " +
                             std::to_string(l.connects.load()) + ", open failures " + std::to_string(l.open_failures.load()) +
                             ", disconnects " + std::to_string(l.disconnects.load());
    if (text != last_status_) ctx.event("status: " + text);
    last_status_ = text;
  }

  OutputPort accel_out_, lost_out_, drift_out_;
  Param<std::string> device_, format_;
  Param<std::int64_t> baud_, adc_bits_, clock_blocks_;
  Param<double> vref_, rate_, clock_block_, status_period_;
  ReconnectParams reconnect_;

  Handoff<AdcSample> samples_;
  ArrivalGate<AdcSample> gate_;
  Handoff<DeviceNote> events_{4096};
  std::unique_ptr<AdcDriver> driver_;
  RunClock clock_;
  DeviceReporter reporter_;
  Time last_t_ = 0, next_status_ = 0, next_heartbeat_ = 0;
  std::string last_status_;
  std::uint64_t counted_ = 0;
};

}  // namespace

KindDescriptor serial_adc_kind() {
  return kind<SerialAdcNode>("devices.serial_adc",
                             "accelerometer through a serial ADC link: CRC-checked frames, lost frames counted, device clock mapped");
}

}  // namespace tipcast::devices
