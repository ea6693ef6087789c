#include "emulators.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>

namespace devices_test {

namespace {
using SteadyClock = std::chrono::steady_clock;
double steady_s() { return std::chrono::duration<double>(SteadyClock::now().time_since_epoch()).count(); }
void sleep_until_s(double t) {
  const double now = steady_s();
  if (t > now) std::this_thread::sleep_for(std::chrono::duration<double>(t - now));
}
}  // namespace

// ---------------------------------------------------------------------------------------

PtyDevice::PtyDevice(std::filesystem::path link) : link_(std::move(link)) {}

PtyDevice::~PtyDevice() { unplug(); }

void PtyDevice::plug() {
  if (master_ >= 0) return;
  char name[256];
  if (openpty(&master_, &slave_, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
  termios tio{};
  tcgetattr(slave_, &tio);
  cfmakeraw(&tio);
  tcsetattr(slave_, TCSANOW, &tio);
  std::error_code ec;
  std::filesystem::remove(link_, ec);
  std::filesystem::create_symlink(name, link_);
}

void PtyDevice::unplug() {
  std::error_code ec;
  std::filesystem::remove(link_, ec);
  if (master_ >= 0) close(master_);
  if (slave_ >= 0) close(slave_);
  master_ = slave_ = -1;
}

bool PtyDevice::write_all(const void* data, std::size_t size) {
  const auto* p = static_cast<const char*>(data);
  while (size > 0) {
    if (master_ < 0) return false;
    const ssize_t n = ::write(master_, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN) {
        pollfd pfd{master_, POLLOUT, 0};
        poll(&pfd, 1, 10);
        continue;
      }
      return false;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

std::string PtyDevice::read_some(int timeout_ms) {
  if (master_ < 0) return {};
  pollfd pfd{master_, POLLIN, 0};
  if (poll(&pfd, 1, timeout_ms) <= 0 || !(pfd.revents & POLLIN)) return {};
  char buf[256];
  const ssize_t n = ::read(master_, buf, sizeof buf);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string{};
}

// ---------------------------------------------------------------------------------------

EmulatedArduino::EmulatedArduino(std::filesystem::path link, int burst, int max_bursts, double line_rate_hz)
    : pty_(std::move(link)), burst_(burst), max_bursts_(max_bursts), line_period_s_(1.0 / line_rate_hz) {}

EmulatedArduino::~EmulatedArduino() { stop(); }

void EmulatedArduino::start() {
  pty_.plug();
  thread_ = std::thread([this] { run(); });
}

void EmulatedArduino::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void EmulatedArduino::garbage_at(std::size_t index, std::string text) {
  std::lock_guard lock(mutex_);
  garbage_.emplace_back(index, std::move(text));
}

void EmulatedArduino::unplug_after(int burst, double gap_s) {
  std::lock_guard lock(mutex_);
  unplug_after_ = burst;
  unplug_gap_s_ = gap_s;
}

std::string EmulatedArduino::commands() const {
  std::lock_guard lock(mutex_);
  return commands_;
}

std::vector<PrintedLine> EmulatedArduino::lines() const {
  std::lock_guard lock(mutex_);
  return lines_;
}

std::pair<int, int> EmulatedArduino::levels(std::int64_t position) {
  static const std::pair<int, int> table[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  return table[((position % 4) + 4) % 4];
}

std::int64_t EmulatedArduino::expected_x4(const std::vector<PrintedLine>& lines) {
  std::int64_t total = 0;
  const PrintedLine* first = nullptr;
  const PrintedLine* last = nullptr;
  for (const auto& l : lines) {
    if (l.garbage) continue;
    if (!first || l.connection != first->connection) {
      if (first) total += last->position - first->position;
      first = &l;
    }
    last = &l;
  }
  if (first) total += last->position - first->position;
  return total;
}

std::int64_t EmulatedArduino::expected_x2(const std::vector<PrintedLine>& lines) {
  // A edges between states: A changes on 0->1 and 2->3, so the edges passed from state 0 to
  // state p number floor((p + 1) / 2).
  const auto edges = [](std::int64_t p) {
    const std::int64_t q = p + 1;
    return q >= 0 ? q / 2 : -((-q + 1) / 2);
  };
  std::int64_t total = 0;
  const PrintedLine* first = nullptr;
  const PrintedLine* last = nullptr;
  for (const auto& l : lines) {
    if (l.garbage) continue;
    if (!first || l.connection != first->connection) {
      if (first) total += edges(last->position) - edges(first->position);
      first = &l;
    }
    last = &l;
  }
  if (first) total += edges(last->position) - edges(first->position);
  return total;
}

void EmulatedArduino::run() {
  while (!stop_) {
    const std::string in = pty_.read_some(10);
    for (const char ch : in) {
      if (bursts_ >= max_bursts_) continue;  // done: reads, obeys and records nothing
      {
        std::lock_guard lock(mutex_);
        commands_.push_back(ch);
      }
      if (ch >= '0' && ch <= '9') {
        burst(ch - '0');
        if (stop_) return;
      } else if (ch == 'a' || ch == 'c') {
        dir_ = ch;
      }
    }
  }
}

void EmulatedArduino::burst(int digit) {
  double next = steady_s();
  const int step_every = 10 - digit;
  for (int i = 0; i < burst_ && !stop_; ++i) {
    if (digit > 0 && i % step_every == step_every - 1) position_ += dir_ == 'c' ? 1 : -1;
    std::string text;
    bool garbage = false;
    {
      std::lock_guard lock(mutex_);
      for (const auto& [index, g] : garbage_) {
        if (index == lines_.size()) {
          text = g + "\r\n";
          garbage = true;
        }
      }
      if (!garbage) {
        const auto [a, b] = levels(position_);
        text = std::to_string(a) + "," + std::to_string(b) + "\r\n";
      }
      lines_.push_back(PrintedLine{digit, dir_, position_, connection_, garbage});
    }
    pty_.write_all(text.data(), text.size());
    next += line_period_s_;
    sleep_until_s(next);
  }
  const int done = ++bursts_;
  int unplug_after;
  double gap;
  {
    std::lock_guard lock(mutex_);
    unplug_after = unplug_after_;
    gap = unplug_gap_s_;
  }
  if (done == unplug_after) {
    waiting_unplug_ = true;
    while (!release_unplug_ && !stop_) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    waiting_unplug_ = false;
    pty_.unplug();
    sleep_until_s(steady_s() + gap);
    {
      std::lock_guard lock(mutex_);
      ++connection_;
    }
    dir_ = 'c';  // the board resets when it is plugged in again
    pty_.plug();
  }
}

// ---------------------------------------------------------------------------------------

EmulatedAdc::EmulatedAdc(std::filesystem::path link, Script script) : pty_(std::move(link)), script_(std::move(script)) {}

EmulatedAdc::~EmulatedAdc() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void EmulatedAdc::start() {
  pty_.plug();
  thread_ = std::thread([this] { run(); });
}

std::array<std::uint16_t, 3> EmulatedAdc::counts_of(int k) {
  return {static_cast<std::uint16_t>(k % 4096), static_cast<std::uint16_t>((k * 7 + 100) % 4096),
          static_cast<std::uint16_t>(4095 - k % 4096)};
}

double EmulatedAdc::sampled_at(int k) const {
  std::lock_guard lock(mutex_);
  return host_start_s_ + k / script_.rate_hz;
}

void EmulatedAdc::run() {
  const std::set<int> skip(script_.skip.begin(), script_.skip.end());
  const std::set<int> corrupt(script_.corrupt.begin(), script_.corrupt.end());
  const std::set<int> garbage(script_.garbage.begin(), script_.garbage.end());
  // Let the node open the port first: the terminal buffers little.
  sleep_until_s(steady_s() + 0.2);
  const double start = steady_s();
  {
    std::lock_guard lock(mutex_);
    host_start_s_ = start;
  }
  std::string packet;
  for (int k = 0; k < script_.frames && !stop_; ++k) {
    if (garbage.count(k)) {
      if (script_.text) packet.append("\x01noise,,\r\n");
      else packet.append("\x5A\x00garbage\xA5", 10);
    }
    if (!skip.count(k)) {
      tipcast::devices::AdcFrame f;
      f.seq = static_cast<std::uint16_t>(k & 0xFFFF);
      // The device clock runs (1 + drift) device seconds per host second.
      f.device_us = script_.start_us + static_cast<std::uint32_t>(std::llround(k / script_.rate_hz * (1.0 + script_.drift) * 1e6));
      f.counts = counts_of(k);
      if (script_.text) {
        std::string line = tipcast::devices::format_adc_text(f, true);
        if (corrupt.count(k)) line.back() = line.back() == '0' ? '1' : '0';
        packet.append(line).append("\r\n");
      } else {
        auto bytes = tipcast::devices::encode_adc_frame(f);
        if (corrupt.count(k)) bytes[14] ^= 0x5A;
        packet.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
      }
    }
    if ((k + 1) % script_.per_packet == 0 || k + 1 == script_.frames) {
      // A packet leaves once its last frame is sampled.
      sleep_until_s(start + (k + 1) / script_.rate_hz);
      pty_.write_all(packet.data(), packet.size());
      packet.clear();
    }
  }
  done_ = true;
  while (!stop_) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

}  // namespace devices_test
