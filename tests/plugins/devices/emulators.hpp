// Emulated hardware behind pseudo-terminals, for the device node tests: the E.1 Arduino with
// a simulated encoder wheel, and a serial ADC streaming frames. Each device sits behind a
// symbolic link (as /dev/serial/by-id/ links do), so a test can pull it and plug it back.
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "tipcast/devices/adc_frame.hpp"

namespace devices_test {

/// A pseudo-terminal pair in raw mode, reachable through a symbolic link to its slave.
class PtyDevice {
 public:
  explicit PtyDevice(std::filesystem::path link);
  ~PtyDevice();
  PtyDevice(const PtyDevice&) = delete;
  PtyDevice& operator=(const PtyDevice&) = delete;

  /// Opens a new pair and points the link at its slave.
  void plug();
  /// Removes the link and closes the pair: the reader sees the device vanish.
  void unplug();
  bool plugged() const { return master_ >= 0; }
  int master() const { return master_; }
  /// Writes everything (waiting while the terminal's buffer is full). False once unplugged.
  bool write_all(const void* data, std::size_t size);
  /// Reads what is available within `timeout_ms`; empty on timeout.
  std::string read_some(int timeout_ms);

 private:
  std::filesystem::path link_;
  int master_ = -1, slave_ = -1;
};

/// What the emulated Arduino did on each encoder line it printed.
struct PrintedLine {
  int digit = 0;
  char dir = 'c';
  std::int64_t position = 0;  ///< wheel position in quadrature states after the line
  int connection = 0;         ///< which plug() it was printed on
  bool garbage = false;       ///< a garbage line instead of levels
};

/// The Appendix E.1 firmware: a speed digit runs a burst of `burst` lines "A,B" (the levels
/// of the wheel's quadrature encoder, which moves one state every (10 - digit) lines in the
/// direction last set by 'a' (-1) or 'c' (+1)); commands wait in the line's buffer during a
/// burst. After `max_bursts` bursts it executes no more commands.
class EmulatedArduino {
 public:
  EmulatedArduino(std::filesystem::path link, int burst, int max_bursts, double line_rate_hz);
  ~EmulatedArduino();
  void start();
  void stop();
  /// Replaces line number `index` (0-based, over the whole run) by `text`.
  void garbage_at(std::size_t index, std::string text);
  /// After burst number `burst` (1-based) ends: wait for release_unplug() (so the test can
  /// first see every line reach the node: bytes in flight would be lost with the cable),
  /// unplug, wait `gap_s`, plug again.
  void unplug_after(int burst, double gap_s);
  bool waiting_to_unplug() const { return waiting_unplug_.load(); }
  void release_unplug() { release_unplug_ = true; }

  std::string commands() const;
  std::vector<PrintedLine> lines() const;
  int bursts() const { return bursts_.load(); }
  bool done() const { return bursts_.load() >= max_bursts_; }

  /// Levels of a wheel position: 0 -> (0,0), 1 -> (1,0), 2 -> (1,1), 3 -> (0,1).
  static std::pair<int, int> levels(std::int64_t position);
  /// Expected counts over the printed lines, decoder restarted on every connection.
  static std::int64_t expected_x4(const std::vector<PrintedLine>& lines);
  static std::int64_t expected_x2(const std::vector<PrintedLine>& lines);

 private:
  void run();
  void burst(int digit);

  PtyDevice pty_;
  int burst_, max_bursts_;
  double line_period_s_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> bursts_{0};
  std::atomic<bool> waiting_unplug_{false}, release_unplug_{false};
  mutable std::mutex mutex_;
  std::string commands_;
  std::vector<PrintedLine> lines_;
  std::vector<std::pair<std::size_t, std::string>> garbage_;
  int unplug_after_ = -1;
  double unplug_gap_s_ = 0.0;
  char dir_ = 'c';
  std::int64_t position_ = 5;
  int connection_ = 0;
};

/// A serial ADC streaming frames at `rate_hz` of its own clock, which runs `drift` fast
/// (device seconds per host second minus 1) from `start_us`; frames are written in USB-like
/// packets of `per_packet`. Frames listed in `skip` are never sent (lost), those in
/// `corrupt` are sent with a damaged CRC (or checksum), and garbage bytes (a garbage line
/// in text form) are written before the frames listed in `garbage`. Frame k carries seq k mod 65536 and counts derived from k.
class EmulatedAdc {
 public:
  struct Script {
    int frames = 11000;
    double rate_hz = 11000.0;
    double drift = 0.0;
    std::uint32_t start_us = 0;
    int per_packet = 11;
    bool text = false;
    std::vector<int> skip, corrupt, garbage;
  };
  EmulatedAdc(std::filesystem::path link, Script script);
  ~EmulatedAdc();
  void start();
  bool done() const { return done_.load(); }
  /// The counts frame k carries.
  static std::array<std::uint16_t, 3> counts_of(int k);
  /// Host steady-clock seconds at which frame k was sampled (valid once sent).
  double sampled_at(int k) const;

 private:
  void run();
  PtyDevice pty_;
  Script script_;
  std::thread thread_;
  std::atomic<bool> done_{false}, stop_{false};
  mutable std::mutex mutex_;
  double host_start_s_ = 0.0;
};

}  // namespace devices_test
