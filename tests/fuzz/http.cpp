// Target "http": the bytes a client sends on the monitoring server's port, read the way
// the HTTP session reads them (server/src/monitor_server.cpp): a Beast request parser with
// http_routes::limit()'s limits, fed from a read buffer of http_routes::kHeaderLimit bytes
// in the chunks the socket happens to deliver, then http_routes::read_outcome() and
// http_routes::route(); keep-alive requests follow one another on the same bytes.
//
// Input: byte 0 seeds the chunk sizes (1 to 2048 bytes), the rest is the stream.
//
// Properties beyond "no crash":
//   - the parser never takes more bytes than the buffer holds, and a request's body never
//     exceeds the body limit;
//   - a route is consistent with the request: WebSocket kinds only for upgrades, an asset
//     only for its own path, 405 exactly for methods other than GET and HEAD, a decoded
//     token no longer than the target;
//   - the answer the session builds for a route (status, keep-alive, body) serialises.
#include <cmath>
#include <algorithm>
#include <sstream>
#include <string>

#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "../../server/src/http_routes.hpp"
#include "fuzz_target.hpp"

namespace tipcast_fuzz {

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace routes = tipcast::server::http_routes;

constexpr std::size_t kMaxBody = 1 << 16;  // ServerOptions::max_message_bytes' default

/// Checks the route and builds the answer; true when the connection would stay open.
bool answer(const routes::Request& req, const routes::Route& r) {
  using Kind = routes::Route::Kind;
  const std::string_view target(req.target().data(), req.target().size());
  const std::string_view path = routes::target_path(target);
  FUZZ_CHECK(path.size() <= target.size() && target.substr(0, path.size()) == path);
  FUZZ_CHECK(path.find('?') == std::string_view::npos);
  const bool upgrade = beast::websocket::is_upgrade(req);
  const bool ws_kind = r.kind == Kind::websocket || r.kind == Kind::websocket_wrong_path ||
                       r.kind == Kind::websocket_no_subprotocol;
  FUZZ_CHECK(ws_kind == upgrade);
  FUZZ_CHECK((r.kind == Kind::asset) == (r.asset != nullptr));
  if (r.asset) FUZZ_CHECK(r.asset->path == path);
  if (!upgrade) {
    const bool get_or_head = req.method() == http::verb::get || req.method() == http::verb::head;
    FUZZ_CHECK((r.kind == Kind::method_not_allowed) == !get_or_head);
  }
  if (r.token) FUZZ_CHECK(r.token->size() <= target.size());
  if (r.kind == Kind::websocket) FUZZ_CHECK(path == "/");
  // The history's query: only on its path; a refused one says why; an accepted `seconds` is usable.
  if (r.kind == Kind::history || r.kind == Kind::bad_request) FUZZ_CHECK(path == "/api/history");
  if (r.kind == Kind::bad_request) FUZZ_CHECK(!r.error.empty());
  if (r.seconds) FUZZ_CHECK(std::isfinite(*r.seconds) && *r.seconds > 0);

  http::response<http::string_body> res;
  bool keep = false;
  if (ws_kind) {
    res = http::response<http::string_body>(r.kind == Kind::websocket ? http::status::switching_protocols
                                                                      : http::status::bad_request, 11);
    res.keep_alive(false);
  } else {
    res.version(req.version());
    res.keep_alive(req.keep_alive());
    res.result(r.kind == Kind::not_found ? http::status::not_found
               : r.kind == Kind::method_not_allowed ? http::status::method_not_allowed : http::status::ok);
    res.body() = r.asset ? std::string(r.asset->body.substr(0, 64)) : std::string("ok\n");
    keep = res.keep_alive();
  }
  res.set(http::field::server, "tipcast");
  res.prepare_payload();
  std::ostringstream out;
  out << res;
  FUZZ_CHECK(!out.str().empty());
  return keep;
}

}  // namespace

int http(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::uint32_t state = data[0] * 2654435761u + 7;
  std::string_view input(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string buffer;  // the session's flat_buffer, at most kHeaderLimit bytes
  for (int request = 0; request < 16; ++request) {
    routes::Parser parser;
    routes::limit(parser, kMaxBody);
    beast::error_code ec;
    bool eof = false;
    while (!parser.is_done()) {
      if (!buffer.empty()) {
        const std::size_t used = parser.put(boost::asio::buffer(buffer), ec);
        FUZZ_CHECK(used <= buffer.size());
        buffer.erase(0, used);
        if (ec == http::error::need_more) {
          ec = {};
        } else if (ec) {
          break;
        } else if (used > 0) {
          continue;  // progress (the header, part of a body): parse on
        }
      }
      // More bytes needed.
      if (input.empty()) {
        // The client closed: what Beast's read does at the end of the stream.
        if (parser.got_some()) {
          parser.put_eof(ec);
          if (!ec && !parser.is_done()) ec = http::error::partial_message;
        } else {
          ec = http::error::end_of_stream;
        }
        eof = true;
        break;
      }
      if (buffer.size() >= routes::kHeaderLimit) {
        ec = http::error::buffer_overflow;
        break;
      }
      state = state * 1664525u + 1013904223u;
      const std::size_t room = routes::kHeaderLimit - buffer.size();
      const std::size_t n = std::min({input.size(), room, static_cast<std::size_t>(1 + (state >> 21))});
      buffer.append(input.substr(0, n));
      input.remove_prefix(n);
    }
    const routes::ReadOutcome outcome = routes::read_outcome(ec);
    if (outcome != routes::ReadOutcome::request) {
      FUZZ_CHECK(ec);
      return 0;
    }
    FUZZ_CHECK(parser.is_done());
    const routes::Request req = parser.release();
    FUZZ_CHECK(req.body().size() <= kMaxBody);
    if (!answer(req, routes::route(req)) || eof) return 0;
  }
  return 0;
}

}  // namespace tipcast_fuzz
