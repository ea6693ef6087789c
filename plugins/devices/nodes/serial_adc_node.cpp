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
#include "tipcast/sdk/node.hpp"
#include "tipcast/sdk/plugin.hpp"

#include "device_node.hpp"
#include "serial_adc_params.hpp"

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

AdcStreamParser::Format adc_format(const std::string& name) {
  return name == "text" ? AdcStreamParser::Format::text : AdcStreamParser::Format::binary;
}

/// Parses frames and maps their clock on the serial link's thread.
class AdcDriver {
 public:
  AdcDriver(SerialAdcParams s, Handoff<AdcSample>& samples, Handoff<DeviceNote>& events)
      : s_(std::move(s)), samples_(samples), events_(events), parser_(adc_format(s_.format)), clock_(s_.clock) {
    link_ = std::make_unique<SerialLink>(
        s_.link, s_.reconnect,
        SerialLink::Handlers{[this](std::span<const std::uint8_t> b, SteadyClock::time_point at) { on_data(b, at); },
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
                              std::string(adc_format(s_.format) == AdcStreamParser::Format::binary ? "bytes outside frames skipped"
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

  SerialAdcParams s_;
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

class SerialAdcNode final : public DeviceNode<AdcSample> {
 public:
  SerialAdcNode() : DeviceNode("devices.serial_adc") {}

  void setup(NodeSpec& spec) override {
    spec.source();
    spec.device();
    accel_out_ = spec.output("accel", MessageType::vector3, "ADC channels 0, 1, 2 (accelerometer x, y, z) in volts, device-timed");
    lost_out_ = spec.output("lost", MessageType::count, "frames lost so far, from the sequence numbers");
    drift_out_ = spec.output("clock_drift", MessageType::scalar,
                             "fitted host seconds per device second minus 1 (negative: the device clock runs fast)");
    spec.params(params_, "serial ADC");
  }

  void configure(ConfigureContext&) override {
    full_scale_ = std::ldexp(1.0, static_cast<int>(params_.adc_bits)) - 1.0;
  }

 private:
  void start_device(Context&) override {
    // Ten seconds of frames may wait for the node before the oldest are dropped.
    items().set_capacity(static_cast<std::size_t>(std::max(1024.0, 10.0 * params_.rate)));
    driver_ = std::make_unique<AdcDriver>(params_, items(), events());
    driver_->start();
  }
  void stop_device() override { driver_.reset(); }

  Time arrival(const AdcSample& s) const override { return clock().to_run_seconds(s.arrival_s); }

  void publish(Context& ctx, const AdcSample& s) override {
    const Time arrived = std::clamp(clock().to_run_seconds(s.arrival_s), Time{0}, ctx.now());
    if (s.new_loss) ctx.publish(lost_out_, arrived, Count{static_cast<std::int64_t>(s.lost_total)});
    if (s.drift) ctx.publish(drift_out_, arrived, Scalar{*s.drift});
    if (std::any_of(s.counts.begin(), s.counts.end(), [&](std::uint16_t c) { return c > full_scale_; })) {
      ctx.count_drop();
      warn(ctx, "sample above the " + std::to_string(params_.adc_bits) + "-bit full scale, frame dropped");
      return;
    }
    const Time t = std::clamp(clock().to_run_seconds(s.host_s), last_t_, ctx.now());
    last_t_ = t;
    const double k = params_.vref / full_scale_;
    ctx.publish(accel_out_, t, Vector3{s.counts[0] * k, s.counts[1] * k, s.counts[2] * k});
  }

  std::uint64_t discarded() const override {
    return driver_->crc_errors() + driver_->garbage() + driver_->duplicates() + items().dropped();
  }

  double status_period() const override { return params_.status_period; }
  std::string status_text() const override {
    const auto& l = driver_->link_counters();
    return "frames " + std::to_string(driver_->frames()) + ", lost " + std::to_string(driver_->lost()) +
           ", crc errors " + std::to_string(driver_->crc_errors()) + ", garbage " + std::to_string(driver_->garbage()) +
           ", duplicates " + std::to_string(driver_->duplicates()) + ", restarts " + std::to_string(driver_->restarts()) +
           ", connects " + std::to_string(l.connects.load()) + ", open failures " + std::to_string(l.open_failures.load()) +
           ", disconnects " + std::to_string(l.disconnects.load());
  }

  OutputPort accel_out_, lost_out_, drift_out_;
  SerialAdcParams params_;
  double full_scale_ = 0.0;  ///< counts, 2^adc_bits - 1

  std::unique_ptr<AdcDriver> driver_;
  Time last_t_ = 0;
};

}  // namespace

KindDescriptor serial_adc_kind() {
  return kind<SerialAdcNode>("devices.serial_adc",
                             "accelerometer through a serial ADC link: CRC-checked frames, lost frames counted, device clock mapped");
}

}  // namespace tipcast::devices
