// A serial port on its own thread (Boost.Asio serial_port), reopened with backoff.
//
// start() launches the I/O thread. It opens the device (8N1, no flow control, the given
// baud rate), reads whatever arrives and hands each chunk, with its arrival time on the
// steady clock, to on_data(). A failed open (no such device, permission denied, not a
// serial port) or a lost connection (the USB cable pulled: read error or end of file)
// is reported through on_status() with a readable reason and retried after a backoff
// (ReconnectParams, reconnect.hpp) that doubles from its `min_s` up to its `max_s` and
// returns to the minimum once a connection lasted `min_s`. Every callback runs on the I/O thread;
// write() and post() may be called from any thread and never block.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "tipcast/devices/reconnect.hpp"

namespace tipcast::devices {

using SteadyClock = std::chrono::steady_clock;

/// What to open. A node describes these fields itself (each device has its own default
/// device, baud rate and limits).
struct SerialLinkOptions {
  std::string device;
  std::int64_t baud = 9600;
};

enum class LinkStatus : std::uint8_t {
  connected,     ///< opened and configured
  open_failed,   ///< could not open (the text says why); a retry follows
  disconnected,  ///< the connection was lost; a reopen follows
};

struct SerialLinkCounters {
  std::atomic<std::uint64_t> connects{0}, open_failures{0}, disconnects{0}, bytes_in{0}, bytes_out{0},
      writes_dropped{0};
};

class SerialLink {
 public:
  struct Handlers {
    std::function<void(std::span<const std::uint8_t>, SteadyClock::time_point)> on_data;
    std::function<void(LinkStatus, const std::string&)> on_status;
  };
  SerialLink(SerialLinkOptions options, ReconnectParams backoff, Handlers handlers);
  ~SerialLink();  ///< stops and joins the thread
  SerialLink(const SerialLink&) = delete;
  SerialLink& operator=(const SerialLink&) = delete;

  void start();
  void stop();
  /// Queues bytes to send; dropped (and counted) while not connected.
  void write(std::string bytes);
  /// Runs `fn` on the I/O thread.
  void post(std::function<void()> fn);
  /// Runs `fn` on the I/O thread after `delay_s` (never, once stopped).
  void post_after(double delay_s, std::function<void()> fn);
  bool connected() const { return connected_.load(); }
  const SerialLinkCounters& counters() const { return counters_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> connected_{false};
  SerialLinkCounters counters_;
};

/// The reason a failed open gives, in words a user can act on.
std::string describe_open_error(const std::string& device, int errno_value, const std::string& system_text);

}  // namespace tipcast::devices
