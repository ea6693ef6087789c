// The reader-thread pattern every device node follows, in one place (device_thread.hpp has
// its parts). A device node declares its ports and parameters in setup() as any node does;
// this base owns process() and finish():
//
//   process():  map the steady clock onto run time (RunClock::observe; throws off the
//               realtime clock) -> start the device thread on the first call -> the node's
//               own input, if any (on_input) -> say what the thread reported (one
//               DeviceReporter: repeats once, warnings counted) -> publish every item that
//               has arrived by now, in order (ArrivalGate; the rest waits for a wake-up at
//               its arrival) -> count what was discarded since the last call (the node's
//               `dropped`) -> the status event, every status period while it changes ->
//               keep a heartbeat wake-up pending (every 0.1 s) so the run lasts its duration
//   finish():   stop the device thread, then say what it reported last
//
// A node keeps what is its own: starting and stopping its thread (which pushes Items into
// items() and DeviceNotes into events()), an item's arrival on the run clock, publishing
// one item, what it counts as discarded, and its status text.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "tipcast/devices/device_thread.hpp"
#include "tipcast/sdk/node.hpp"

namespace tipcast::devices {

template <class Item>
class DeviceNode : public Node {
 public:
  /// `kind` names the node kind in the realtime-clock error ("devices.camera").
  explicit DeviceNode(std::string kind) : kind_(std::move(kind)) {}

  void process(Context& ctx) final {
    clock_.observe(ctx.now(), kind_);
    if (!started_) start(ctx);
    on_input(ctx);
    reporter_.say(ctx, events_.take());
    gate_.publish(ctx, items_, [&](const Item& item) { return arrival(item); },
                  [&](const Item& item) { publish(ctx, item); });
    if (const std::uint64_t d = discarded(); d > counted_) {
      ctx.count_drop(d - counted_);
      counted_ = d;
    }
    report_status(ctx);
    // The heartbeat keeps the run alive and the status current; the data itself comes
    // through the waker, and an input's delivery must not start heartbeats of its own.
    if (!ctx.has_input() && ctx.now() >= next_heartbeat_) {
      next_heartbeat_ = ctx.now() + kNanosPerSecond / 10;
      if (next_heartbeat_ <= ctx.end_time()) ctx.wake_at(next_heartbeat_);
    }
  }

  void finish(Context& ctx) final {
    stop_device();
    reporter_.say(ctx, events_.take());
  }

 protected:
  /// Creates and starts the device thread, handing it items() and events() (their waker
  /// is set already).
  virtual void start_device(Context& ctx) = 0;
  /// Stops and joins the device thread (it must not touch items() or events() after).
  virtual void stop_device() = 0;
  /// After the thread started, before anything is published: the node's own input.
  virtual void on_input(Context& /*ctx*/) {}
  /// When `item` reached the computer, in run time (clock()).
  virtual Time arrival(const Item& item) const = 0;
  /// Publishes one item that has arrived by now.
  virtual void publish(Context& ctx, const Item& item) = 0;
  /// Everything discarded so far (rejected input, items dropped by a full hand-over);
  /// never decreases. The node's `dropped` follows it.
  virtual std::uint64_t discarded() const = 0;
  /// Seconds between status events; 0: none.
  virtual double status_period() const { return 0.0; }
  /// The counters, for the status event ("status: TEXT", said when it changed).
  virtual std::string status_text() const { return {}; }

  Handoff<Item>& items() { return items_; }
  const Handoff<Item>& items() const { return items_; }
  Handoff<DeviceNote>& events() { return events_; }
  const Handoff<DeviceNote>& events() const { return events_; }
  const RunClock& clock() const { return clock_; }
  /// A warning of the node's own, said as the thread's are.
  void warn(Context& ctx, std::string text) { reporter_.say(ctx, DeviceNote::Kind::warning, std::move(text)); }

 private:
  void start(Context& ctx) {
    const auto waker = ctx.waker();
    items_.set_waker(waker);
    events_.set_waker(waker);
    start_device(ctx);
    started_ = true;
    next_status_ = ctx.now() + seconds_to_time(status_period());
  }

  void report_status(Context& ctx) {
    const double period = status_period();
    if (period <= 0 || ctx.now() < next_status_) return;
    next_status_ = ctx.now() + seconds_to_time(period);
    const std::string text = status_text();
    if (text != last_status_) ctx.event("status: " + text);
    last_status_ = text;
  }

  std::string kind_;
  Handoff<Item> items_;
  ArrivalGate<Item> gate_;
  Handoff<DeviceNote> events_{4096};
  RunClock clock_;
  DeviceReporter reporter_;
  bool started_ = false;
  Time next_status_ = 0, next_heartbeat_ = 0;
  std::string last_status_;
  std::uint64_t counted_ = 0;
};

}  // namespace tipcast::devices
