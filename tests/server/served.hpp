// What the server's tests share: a pipeline run in-process on its own thread with a
// server on a free port (Served), a synchronous Beast Foxglove client (Client), one-shot
// HTTP requests and the status of a WebSocket upgrade written by hand.
#pragma once

#include <sys/socket.h>
#include <sys/time.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "harness.hpp"
#include "tipcast/server/monitor.hpp"

namespace server_test {


namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using tipcast::server::ServerOptions;

inline constexpr const char* kToken = "s3cret-token";

// A constant 1.0 through a gain: the gain's output shows the gain parameter directly.
inline constexpr const char* kPipeline = R"(
name: monitor_test
clock: realtime
duration: 600
nodes:
  src: {kind: basic.signal, params: {shape: constant, amplitude: 1.0, offset: 0.0, rate: 200}}
  gain: {kind: basic.gain, params: {gain: 1.0}, inputs: {in: src/out}}
)";

/// A pipeline running on its own thread with a server in front of it.
class Served {
 public:
  explicit Served(ServerOptions options = make_options(), const std::string& yaml = kPipeline,
                  tipcast::ClockMode clock = tipcast::ClockMode::realtime, double duration_s = 600,
                  bool start_now = true) {
    tipcast::RunOptions run;
    run.clock = clock;
    run.duration = tipcast::seconds_to_time(duration_s);
    runtime_ = std::make_unique<tipcast::Runtime>(tipcast_test::build_pipeline(yaml), run);
    server_ = tipcast::server::start_monitor(*runtime_, options);
    const std::string addr = server_->address();
    port_ = static_cast<unsigned short>(std::stoi(addr.substr(addr.rfind(':') + 1)));
    if (start_now) start();
  }
  ~Served() { stop(); }

  void start() {
    thread_ = std::thread([this] { result_ = runtime_->run(); });
  }

  static ServerOptions make_options() {
    ServerOptions o;
    o.listen = "127.0.0.1:0";
    o.token = kToken;
    return o;
  }

  tipcast::RunResult stop() {
    if (thread_.joinable()) {
      runtime_->request_stop();
      thread_.join();
    }
    return result_;
  }
  /// Waits for the run to end by itself (fast clock).
  tipcast::RunResult join() {
    if (thread_.joinable()) thread_.join();
    return result_;
  }
  unsigned short port() const { return port_; }
  tipcast::server::MonitorServer& server() { return *server_; }
  tipcast::Runtime& runtime() { return *runtime_; }
  void destroy_server() { server_.reset(); }

 private:
  std::unique_ptr<tipcast::Runtime> runtime_;
  std::unique_ptr<tipcast::server::MonitorServer> server_;
  unsigned short port_ = 0;
  std::thread thread_;
  tipcast::RunResult result_;
};

inline void set_timeout(tcp::socket& s, int seconds) {
  timeval tv{seconds, 0};
  setsockopt(s.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(s.native_handle(), SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
}

/// A synchronous Foxglove client; every read gives up after 10 s.
class Client {
 public:
  struct Frame {
    bool binary = false;
    std::string data;
    json j() const { return json::parse(data); }
  };

  /// Connects and performs the handshake; `ec` and `response` say how it went.
  Client(unsigned short port, const std::string& target = "/", bool subprotocol = true) : ws_(ioc_) {
    tcp::resolver resolver(ioc_);
    net::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    set_timeout(ws_.next_layer(), 10);
    if (subprotocol) {
      ws_.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
        req.set(http::field::sec_websocket_protocol, "foxglove.websocket.v1");
      }));
    }
    ws_.handshake(response, "127.0.0.1", target, ec);
  }

  Frame read() {
    beast::flat_buffer buf;
    ws_.read(buf);
    return Frame{ws_.got_binary(), beast::buffers_to_string(buf.data())};
  }
  json read_json() {
    for (;;) {
      Frame f = read();
      if (!f.binary) return f.j();
    }
  }
  /// Next text message with this op (data frames and other ops are skipped).
  json read_op(const std::string& op) {
    for (;;) {
      json j = read_json();
      if (j.value("op", "") == op) return j;
    }
  }
  /// Next status message, skipping everything else.
  json read_status() { return read_op("status"); }
  Frame read_binary() {
    for (;;) {
      Frame f = read();
      if (f.binary) return f;
    }
  }
  void send(const json& j) {
    ws_.text(true);
    ws_.write(net::buffer(j.dump()));
  }
  void send_raw(const std::string& text, bool binary = false) {
    ws_.binary(binary);
    ws_.write(net::buffer(text));
  }
  /// Reads serverInfo and advertise; returns the channel id of a topic ("/gain/out").
  std::uint32_t channel(const json& advertise, const std::string& topic) {
    for (const json& c : advertise["channels"]) {
      if (c["topic"] == topic) return c["id"];
    }
    ADD_FAILURE() << "no channel " << topic;
    return 0;
  }
  json handshake_messages() {
    server_info = read_op("serverInfo");
    return read_op("advertise");
  }

  beast::error_code ec;
  websocket::response_type response;
  json server_info;

  websocket::stream<tcp::socket>& ws() { return ws_; }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
};

/// One HTTP request over a fresh connection; raw text when `raw` is given.
inline http::response<http::string_body> http_get(unsigned short port, const std::string& target,
                                           http::verb verb = http::verb::get, const std::string& raw = {}) {
  net::io_context ioc;
  tcp::socket socket(ioc);
  tcp::resolver resolver(ioc);
  net::connect(socket, resolver.resolve("127.0.0.1", std::to_string(port)));
  set_timeout(socket, 10);
  if (raw.empty()) {
    http::request<http::empty_body> req(verb, target, 11);
    req.set(http::field::host, "127.0.0.1");
    http::write(socket, req);
  } else {
    net::write(socket, net::buffer(raw));
  }
  beast::flat_buffer buf;
  http::response<http::string_body> res;
  http::read(socket, buf, res);
  return res;
}

/// The HTTP status a WebSocket upgrade request gets (Beast's client does not keep the
/// response of a refused handshake, so the request is written by hand).
inline http::status upgrade_status(unsigned short port, const std::string& target, bool subprotocol) {
  std::string req = "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: Upgrade\r\nUpgrade: websocket\r\n"
                    "Sec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
  if (subprotocol) req += "Sec-WebSocket-Protocol: other, foxglove.websocket.v1\r\n";
  req += "\r\n";
  return http_get(port, "", http::verb::get, req).result();
}

}  // namespace server_test
