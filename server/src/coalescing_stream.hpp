// The layer under each client's WebSocket stream that turns many frames into one socket
// write.
//
// Beast frames every message (websocket::stream::write, the synchronous form) and hands
// the frame's bytes to this layer, which only appends them to a buffer; flush() then writes
// everything appended so far with one async_write, and the next flush waits until that
// write is complete. The cost of a message is thus a frame header and a copy, not a system
// call and a completion, and a client that reads keeps up at any rate loopback carries.
// Beast's own frames (the handshake answer, pings, pongs, the close frame) arrive through
// async_write_some, which appends, flushes and completes at once.
//
// Threads: every call on the session's strand. Lifetime: a socket write in flight holds the
// owner (the session) alive through set_owner's weak pointer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <boost/asio/associated_executor.hpp>
#include <boost/asio/async_result.hpp>
#include <boost/asio/buffer.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <boost/beast/core/bind_handler.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <boost/beast/websocket/teardown.hpp>

namespace tipcast::server {

class CoalescingStream {
 public:
  using next_layer_type = boost::beast::tcp_stream;
  using executor_type = next_layer_type::executor_type;
  using error_code = boost::beast::error_code;

  explicit CoalescingStream(boost::asio::ip::tcp::socket&& socket) : next_(std::move(socket)) {}

  executor_type get_executor() noexcept { return next_.get_executor(); }
  next_layer_type& next_layer() noexcept { return next_; }

  /// The session that owns this stream, kept alive while a socket write is in flight.
  void set_owner(std::weak_ptr<void> owner) { owner_ = std::move(owner); }
  /// Runs after each completed socket write (with its error, if any, and the bytes written),
  /// on the strand.
  void on_written(std::function<void(error_code, std::size_t)> f) { on_written_ = std::move(f); }

  /// True while a socket write is in flight.
  bool writing() const { return writing_; }
  /// Bytes appended and not yet handed to the socket.
  std::size_t pending_bytes() const { return pending_.size(); }
  std::uint64_t socket_writes() const { return socket_writes_; }

  /// Writes what was appended, in one socket write; a no-op while one is in flight (what is
  /// appended meanwhile goes with the next, started when that one completes).
  void flush() {
    if (writing_ || pending_.empty() || failed_) return;
    auto owner = owner_.lock();
    if (!owner) return;
    writing_ = true;
    in_flight_.swap(pending_);
    pending_.clear();
    ++socket_writes_;
    boost::asio::async_write(next_, boost::asio::buffer(in_flight_),
                             [this, owner = std::move(owner)](error_code ec, std::size_t written) {
                               writing_ = false;
                               in_flight_.clear();  // keeps its capacity for the next swap
                               if (ec) failed_ = ec;
                               if (on_written_) on_written_(ec, written);
                               flush();
                               if (!writing_ && after_flush_) std::exchange(after_flush_, nullptr)();
                             });
  }

  /// Runs `f` once everything appended has been written (at once when nothing is pending).
  void when_flushed(std::function<void()> f) {
    if (!writing_ && (pending_.empty() || failed_)) {
      boost::asio::post(get_executor(), std::move(f));
      return;
    }
    after_flush_ = std::move(f);
    flush();
  }

  // SyncReadStream / AsyncReadStream: straight to the socket.
  template <class MutableBuffers>
  std::size_t read_some(const MutableBuffers& buffers) {
    return next_.read_some(buffers);
  }
  template <class MutableBuffers>
  std::size_t read_some(const MutableBuffers& buffers, error_code& ec) {
    return next_.read_some(buffers, ec);
  }
  template <class MutableBuffers, class Token>
  auto async_read_some(const MutableBuffers& buffers, Token&& token) {
    return next_.async_read_some(buffers, std::forward<Token>(token));
  }

  // SyncWriteStream: appends, never blocks; fails once a socket write has failed.
  template <class ConstBuffers>
  std::size_t write_some(const ConstBuffers& buffers, error_code& ec) {
    ec = failed_;
    return ec ? 0 : append(buffers);
  }
  template <class ConstBuffers>
  std::size_t write_some(const ConstBuffers& buffers) {
    error_code ec;
    const std::size_t n = write_some(buffers, ec);
    if (ec) throw boost::system::system_error(ec);
    return n;
  }

  // AsyncWriteStream (Beast's own frames): appends, flushes, completes through the handler's
  // executor (never inline).
  template <class ConstBuffers, class Token>
  auto async_write_some(const ConstBuffers& buffers, Token&& token) {
    return boost::asio::async_initiate<Token, void(error_code, std::size_t)>(
        [this](auto handler, const ConstBuffers& b) {
          const error_code ec = failed_;
          const std::size_t n = ec ? 0 : append(b);
          if (!ec) flush();
          auto ex = boost::asio::get_associated_executor(handler, get_executor());
          boost::asio::post(ex, boost::beast::bind_front_handler(std::move(handler), ec, n));
        },
        token, buffers);
  }

 private:
  template <class ConstBuffers>
  std::size_t append(const ConstBuffers& buffers) {
    std::size_t n = 0;
    for (auto it = boost::asio::buffer_sequence_begin(buffers); it != boost::asio::buffer_sequence_end(buffers); ++it) {
      const boost::asio::const_buffer b(*it);
      pending_.append(static_cast<const char*>(b.data()), b.size());
      n += b.size();
    }
    return n;
  }

  next_layer_type next_;
  std::weak_ptr<void> owner_;
  std::function<void(error_code, std::size_t)> on_written_;
  std::function<void()> after_flush_;
  std::string pending_, in_flight_;
  bool writing_ = false;
  error_code failed_;
  std::uint64_t socket_writes_ = 0;
};

/// Closing handshake: the close frame is written before the socket is shut down.
inline void teardown(boost::beast::role_type role, CoalescingStream& stream, boost::beast::error_code& ec) {
  using boost::beast::websocket::teardown;
  teardown(role, stream.next_layer(), ec);
}

template <class Handler>
void async_teardown(boost::beast::role_type role, CoalescingStream& stream, Handler&& handler) {
  // std::function needs a copyable target; Beast's handlers are move-only.
  auto shared = std::make_shared<std::decay_t<Handler>>(std::forward<Handler>(handler));
  stream.when_flushed([role, &stream, shared] {
    using boost::beast::websocket::async_teardown;
    async_teardown(role, stream.next_layer(), std::move(*shared));
  });
}

}  // namespace tipcast::server
