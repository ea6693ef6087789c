// What the device nodes share: handing data from a device thread to the node, mapping the
// host's steady clock onto run time, and saying what the device thread reports.
//
// A device node never waits for its device. Its thread (the serial link's, the camera's)
// pushes what arrived into a Handoff and calls the runtime's waker (Context::waker), so
// the run loop wakes the node at once; the node's process() takes everything waiting and
// publishes it, and keeps a heartbeat wake-up pending so the run lasts its duration.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "tipcast/sdk/node.hpp"

namespace tipcast::devices {

/// A bounded queue from one thread to the node. push() never blocks for long: past
/// `capacity` the oldest item is dropped and counted.
template <class T>
class Handoff {
 public:
  explicit Handoff(std::size_t capacity = 1 << 16) : capacity_(capacity) {}

  void set_waker(std::function<void()> waker) {
    std::lock_guard lock(mutex_);
    waker_ = std::move(waker);
  }
  void set_capacity(std::size_t capacity) {
    std::lock_guard lock(mutex_);
    capacity_ = capacity;
  }

  /// Device thread: adds an item and wakes the node if this is the first since it last took.
  void push(T item) {
    std::function<void()> wake;
    {
      std::lock_guard lock(mutex_);
      items_.push_back(std::move(item));
      while (items_.size() > capacity_) {
        items_.pop_front();
        ++dropped_;
      }
      if (!wake_pending_) {
        wake_pending_ = true;
        wake = waker_;
      }
    }
    if (wake) wake();
  }

  /// Node: everything waiting, oldest first.
  std::vector<T> take() {
    std::lock_guard lock(mutex_);
    wake_pending_ = false;
    std::vector<T> out(std::make_move_iterator(items_.begin()), std::make_move_iterator(items_.end()));
    items_.clear();
    return out;
  }

  /// Items dropped because the node fell behind by more than `capacity`.
  std::uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }

 private:
  mutable std::mutex mutex_;
  std::deque<T> items_;
  std::size_t capacity_;
  std::uint64_t dropped_ = 0;
  bool wake_pending_ = false;
  std::function<void()> waker_;
};

/// Maps the host's steady clock onto run time. In realtime mode run time is wall time since
/// the run started (speed 1); each process() call observes the pair (now, steady clock)
/// and the offset kept is the least steady - now seen (the run loop is never early).
class RunClock {
 public:
  using SteadyClock = std::chrono::steady_clock;

  /// Call at the start of every process(). Throws when the run is not on the realtime clock
  /// (simulated time more than `tolerance` ahead of the wall since the first call).
  void observe(Time now, const std::string& kind, Time tolerance = 2 * kNanosPerSecond) {
    const auto wall = SteadyClock::now();
    const Time wall_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wall.time_since_epoch()).count();
    const Time offset = wall_ns - now;
    if (!have_ || offset < offset_) offset_ = offset;
    if (!have_) first_offset_ = offset;
    have_ = true;
    if (first_offset_ - offset > tolerance) {
      throw std::runtime_error(kind + " talks to real hardware and needs the realtime clock (clock: realtime, or --realtime); "
                               "this run's simulated time runs ahead of the wall clock");
    }
  }
  /// Run time of a steady-clock instant.
  Time to_run(SteadyClock::time_point tp) const {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(tp.time_since_epoch()).count() - offset_;
  }
  Time to_run_seconds(double steady_s) const { return seconds_to_time(steady_s) - offset_; }

 private:
  bool have_ = false;
  Time offset_ = 0;
  Time first_offset_ = 0;
};

/// Takes what a device thread handed over and publishes, in order, every item that has
/// arrived by now (its arrival mapped to run time): a wake-up that came due late (a
/// heartbeat delivered behind the wall clock) must not publish what arrived after its own
/// time, as that would be delivered before it reached the computer. The rest waits for a
/// wake-up at its arrival.
template <class T>
class ArrivalGate {
 public:
  template <class ArrivalOf, class Publish>
  void publish(Context& ctx, Handoff<T>& handoff, ArrivalOf arrival_of, Publish publish) {
    for (auto& item : handoff.take()) waiting_.push_back(std::move(item));
    const Time now = ctx.now();
    while (!waiting_.empty() && arrival_of(waiting_.front()) <= now) {
      publish(waiting_.front());
      waiting_.pop_front();
    }
    if (now >= wake_) wake_ = -1;
    if (!waiting_.empty()) {
      const Time due = arrival_of(waiting_.front());
      if ((wake_ < 0 || due < wake_) && due <= ctx.end_time()) {
        ctx.wake_at(due);
        wake_ = due;
      }
    }
  }

 private:
  std::deque<T> waiting_;
  Time wake_ = -1;  // a wake-up already asked for
};

/// Seconds of a steady-clock instant, for arithmetic (the clock mapper works in these).
inline double steady_seconds(std::chrono::steady_clock::time_point tp) {
  return std::chrono::duration<double>(tp.time_since_epoch()).count();
}

/// Repeated status texts said once: the first time, then only when the text changes, with
/// how often the previous one occurred. Texts are compared up to their first "; " (so
/// "cannot open X: ...; retrying in 4 s" repeats "...; retrying in 2 s").
class EventDeduper {
 public:
  /// Returns the text to publish, or empty when it repeats the last one.
  std::string filter(const std::string& text) {
    const std::string key = text.substr(0, text.find("; "));
    if (key == last_) {
      ++repeats_;
      return {};
    }
    std::string out = text;
    if (repeats_ > 0) out.append(" (previous message repeated ").append(std::to_string(repeats_)).append(" times)");
    last_ = key;
    repeats_ = 0;
    return out;
  }

 private:
  std::string last_;
  std::uint64_t repeats_ = 0;
};

/// What a device thread has to say, handed to the node (Handoff<DeviceNote>) and said by
/// its DeviceReporter on the run thread.
struct DeviceNote {
  enum class Kind : std::uint8_t {
    event,    ///< for the record (a file's end, the settings a camera granted)
    warning,  ///< the user must see it: cannot open, lost, rejected input (Context::warn)
    opened,   ///< the device is open (an event too; Context::device_opened)
  };
  Kind kind = Kind::event;
  std::string text;
};

/// Says a device node's notes: a repeated text once (EventDeduper), a warning through
/// Context::warn (on the console the first time, counted in the node's `warnings`; its
/// repeats counted with Context::warn_again and reported at the end of the run), the rest
/// as events; tells the runtime when the device opened, so that a run in which it
/// never did fails unless missing devices are allowed (NodeSpec::device).
class DeviceReporter {
 public:
  /// In process(): everything the device thread handed over.
  void say(Context& ctx, std::vector<DeviceNote> notes) {
    for (auto& note : notes) say(ctx, note.kind, std::move(note.text));
  }
  void say(Context& ctx, DeviceNote::Kind kind, std::string text) {
    if (kind == DeviceNote::Kind::opened) ctx.device_opened();
    const std::string shown = dedup_.filter(text);
    if (shown.empty()) {
      // Said once, counted every time (the run reports the repeats at its end).
      if (last_kind_ == DeviceNote::Kind::warning) ctx.warn_again(last_shown_);
      return;
    }
    last_kind_ = kind;
    last_shown_ = shown;
    if (kind == DeviceNote::Kind::warning) {
      ctx.warn(shown);
    } else {
      ctx.event(shown);
    }
  }

 private:
  EventDeduper dedup_;
  DeviceNote::Kind last_kind_ = DeviceNote::Kind::event;
  std::string last_shown_;
};

}  // namespace tipcast::devices
