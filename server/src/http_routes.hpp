// The monitoring server's HTTP request path as pure functions, apart from the I/O: the
// limits a request is read with, what a failed read means, and where a request goes. The
// HTTP session (monitor_server.cpp) reads and answers around them; tests/fuzz/http.cpp
// feeds them bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <boost/beast/core/error.hpp>
#include <boost/beast/http.hpp>

#include "web_assets.hpp"

namespace tipcast::server::http_routes {

using Request = boost::beast::http::request<boost::beast::http::string_body>;
using Parser = boost::beast::http::request_parser<boost::beast::http::string_body>;

/// Largest request line and headers; also the size of a connection's read buffer.
inline constexpr std::size_t kHeaderLimit = 8192;

/// Sets a fresh parser's limits: the headers kHeaderLimit, the body `max_body` bytes.
void limit(Parser& parser, std::size_t max_body);

/// What the end of a read means.
enum class ReadOutcome : std::uint8_t {
  request,    ///< a whole request arrived
  close,      ///< the client left, or was silent too long: close without an answer
  too_large,  ///< answer 413 and close
  malformed,  ///< answer 400 and close
};
ReadOutcome read_outcome(const boost::beast::error_code& ec);

/// Where a request goes.
struct Route {
  enum class Kind : std::uint8_t {
    healthz,                   ///< GET /healthz
    graph,                     ///< GET /api/graph
    asset,                     ///< a dashboard file
    not_found,                 ///< 404
    method_not_allowed,        ///< not GET or HEAD: 405
    websocket,                 ///< a WebSocket upgrade on / asking for the subprotocol
    websocket_wrong_path,      ///< an upgrade elsewhere: 404
    websocket_no_subprotocol,  ///< an upgrade without foxglove.websocket.v1: 400
    history,                   ///< GET /api/history: `topics`, `seconds`
    bad_request,               ///< a known path with a bad query: 400 with `error` as text
  };
  Kind kind = Kind::not_found;
  const WebAsset* asset = nullptr;   ///< asset: the file
  std::optional<std::string> token;  ///< websocket: the decoded `?token=` value, if given
  /// history: the channel names of `?topics=` (comma-separated, decoded; empty items skipped;
  /// none: every kept topic) and `?seconds=` (a finite number > 0; none: the whole window).
  std::vector<std::string> topics;
  std::optional<double> seconds;
  std::string error;  ///< bad_request: why, for the 400 body
};
Route route(const Request& request);

/// Decodes %XX and '+' of a query value.
std::string url_decode(std::string_view s);
/// A request target without its query.
std::string_view target_path(std::string_view target);
/// The decoded value of one query parameter of a target.
std::optional<std::string> query_value(std::string_view target, std::string_view key);
/// True when a Sec-WebSocket-Protocol header lists the Foxglove subprotocol.
bool offers_subprotocol(std::string_view header);

}  // namespace tipcast::server::http_routes
