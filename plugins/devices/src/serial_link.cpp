#include "tipcast/devices/serial_link.hpp"

#include <array>
#include <cerrno>
#include <deque>
#include <thread>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>

namespace tipcast::devices {

namespace asio = boost::asio;

std::string describe_open_error(const std::string& device, int errno_value, const std::string& system_text) {
  std::string text = "cannot open " + device + ": " + system_text;
  if (errno_value == ENOENT || errno_value == ENODEV || errno_value == ENXIO) {
    text.append(" (is the device plugged in? check the path, e.g. ls /dev/ttyACM* /dev/ttyUSB* /dev/serial/by-id/)");
  } else if (errno_value == EACCES || errno_value == EPERM) {
    text.append(" (permission denied: add the user to the group owning the device, usually dialout, and log in again)");
  } else if (errno_value == EBUSY) {
    text.append(" (another program holds the port)");
  } else if (errno_value == ENOTTY || errno_value == EINVAL) {
    text.append(" (not a serial port)");
  }
  return text;
}

struct SerialLink::Impl {
  SerialLink& owner;
  SerialLinkOptions options;
  ReconnectParams backoff;
  Handlers handlers;
  asio::io_context io;
  asio::executor_work_guard<asio::io_context::executor_type> work{io.get_executor()};
  asio::serial_port port{io};
  asio::steady_timer reopen_timer{io};
  std::array<std::uint8_t, 4096> buffer{};
  std::deque<std::string> outbox;
  bool writing = false;
  std::uint64_t generation = 0;  // +1 per connection: completions of an old one are ignored
  bool stopping = false;
  double backoff_s;
  SteadyClock::time_point connected_at{};
  std::thread thread;

  Impl(SerialLink& o, SerialLinkOptions opt, ReconnectParams b, Handlers h)
      : owner(o), options(std::move(opt)), backoff(b), handlers(std::move(h)), backoff_s(backoff.min_s) {}

  void status(LinkStatus s, const std::string& text) {
    if (handlers.on_status) handlers.on_status(s, text);
  }

  void open() {
    if (stopping) return;
    boost::system::error_code ec;
    port.open(options.device, ec);
    if (!ec) {
      using base = asio::serial_port_base;
      port.set_option(base::baud_rate(static_cast<unsigned>(options.baud)), ec);
      if (!ec) port.set_option(base::character_size(8), ec);
      if (!ec) port.set_option(base::parity(base::parity::none), ec);
      if (!ec) port.set_option(base::stop_bits(base::stop_bits::one), ec);
      if (!ec) port.set_option(base::flow_control(base::flow_control::none), ec);
      if (ec) {
        boost::system::error_code ignore;
        port.close(ignore);
      }
    }
    if (ec) {
      owner.counters_.open_failures.fetch_add(1);
      status(LinkStatus::open_failed, describe_open_error(options.device, ec.value(), ec.message()) +
                                          "; retrying in " + std::to_string(backoff_s).substr(0, 4) + " s");
      schedule_reopen();
      return;
    }
    ++generation;
    owner.counters_.connects.fetch_add(1);
    owner.connected_.store(true);
    connected_at = SteadyClock::now();
    status(LinkStatus::connected, "connected to " + options.device + " at " + std::to_string(options.baud) + " baud");
    read();
    if (!outbox.empty()) write_next();
  }

  void schedule_reopen() {
    reopen_timer.expires_after(std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(backoff_s)));
    backoff_s = std::min(backoff_s * 2.0, backoff.max_s);
    reopen_timer.async_wait([this](const boost::system::error_code& ec) {
      if (!ec) open();
    });
  }

  void lost(const boost::system::error_code& ec) {
    if (stopping || !port.is_open()) return;
    boost::system::error_code ignore;
    port.close(ignore);
    owner.connected_.store(false);
    owner.counters_.disconnects.fetch_add(1);
    outbox.clear();
    writing = false;
    const double lasted = std::chrono::duration<double>(SteadyClock::now() - connected_at).count();
    if (lasted >= backoff.min_s) backoff_s = backoff.min_s;
    status(LinkStatus::disconnected, "lost " + options.device + ": " + (ec == asio::error::eof ? std::string("end of file") : ec.message()) +
                                         "; reopening in " + std::to_string(backoff_s).substr(0, 4) + " s");
    schedule_reopen();
  }

  void read() {
    port.async_read_some(asio::buffer(buffer), [this, gen = generation](const boost::system::error_code& ec, std::size_t n) {
      const auto arrival = SteadyClock::now();
      if (gen != generation) return;
      if (ec) {
        if (ec != asio::error::operation_aborted) lost(ec);
        return;
      }
      owner.counters_.bytes_in.fetch_add(n);
      if (handlers.on_data) handlers.on_data(std::span<const std::uint8_t>(buffer.data(), n), arrival);
      if (port.is_open()) read();
    });
  }

  void write_next() {
    if (writing || outbox.empty() || !port.is_open()) return;
    writing = true;
    asio::async_write(port, asio::buffer(outbox.front()), [this, gen = generation](const boost::system::error_code& ec, std::size_t n) {
      if (gen != generation) return;
      writing = false;
      if (ec) {
        if (ec != asio::error::operation_aborted) lost(ec);
        return;
      }
      owner.counters_.bytes_out.fetch_add(n);
      outbox.pop_front();
      write_next();
    });
  }
};

SerialLink::SerialLink(SerialLinkOptions options, ReconnectParams backoff, Handlers handlers)
    : impl_(std::make_unique<Impl>(*this, std::move(options), backoff, std::move(handlers))) {}

SerialLink::~SerialLink() { stop(); }

void SerialLink::start() {
  if (impl_->thread.joinable()) return;
  asio::post(impl_->io, [this] { impl_->open(); });
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

void SerialLink::stop() {
  if (!impl_ || !impl_->thread.joinable()) return;
  asio::post(impl_->io, [this] {
    impl_->stopping = true;
    boost::system::error_code ignore;
    impl_->reopen_timer.cancel();
    impl_->port.close(ignore);
    connected_.store(false);
    impl_->work.reset();
    impl_->io.stop();  // pending timers (reopen, delayed posts) are dropped, not waited for
  });
  impl_->thread.join();
}

void SerialLink::write(std::string bytes) {
  asio::post(impl_->io, [this, b = std::move(bytes)]() mutable {
    if (!impl_->port.is_open()) {
      counters_.writes_dropped.fetch_add(1);
      return;
    }
    impl_->outbox.push_back(std::move(b));
    impl_->write_next();
  });
}

void SerialLink::post(std::function<void()> fn) { asio::post(impl_->io, std::move(fn)); }

void SerialLink::post_after(double delay_s, std::function<void()> fn) {
  asio::post(impl_->io, [this, delay_s, fn = std::move(fn)]() mutable {
    if (impl_->stopping) return;
    auto timer = std::make_shared<asio::steady_timer>(impl_->io);
    timer->expires_after(std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(delay_s)));
    timer->async_wait([timer, this, fn = std::move(fn)](const boost::system::error_code& ec) {
      if (!ec && !impl_->stopping) fn();
    });
  });
}

}  // namespace tipcast::devices
