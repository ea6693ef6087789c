#include "http_routes.hpp"

#include <cctype>
#include <charconv>
#include <cmath>

#include <boost/beast/websocket/rfc6455.hpp>

#include "tipcast/server/monitor.hpp"

namespace tipcast::server::http_routes {

namespace http = boost::beast::http;

namespace {
std::string_view sv(boost::beast::string_view s) { return {s.data(), s.size()}; }

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  return std::tolower(static_cast<unsigned char>(c)) - 'a' + 10;
}
// GET /api/history?topics=/a/b,/c/d&seconds=S
void route_history(std::string_view target, Route& r) {
  r.kind = Route::Kind::history;
  if (auto topics = query_value(target, "topics")) {
    std::string_view rest = *topics;
    while (!rest.empty()) {
      const auto comma = rest.find(',');
      if (comma != 0) r.topics.emplace_back(rest.substr(0, comma));
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
  }
  if (auto seconds = query_value(target, "seconds")) {
    double v = 0.0;
    const char* end = seconds->data() + seconds->size();
    auto [ptr, ec] = std::from_chars(seconds->data(), end, v);
    if (seconds->empty() || ec != std::errc() || ptr != end || !std::isfinite(v) || v <= 0.0) {
      r.kind = Route::Kind::bad_request;
      r.error = "seconds must be a positive number of seconds, not '" + seconds->substr(0, 40) +
                (seconds->size() > 40 ? "...'" : "'");
      return;
    }
    r.seconds = v;
  }
}
}  // namespace

void limit(Parser& parser, std::size_t max_body) {
  parser.header_limit(kHeaderLimit);
  parser.body_limit(max_body);
}

ReadOutcome read_outcome(const boost::beast::error_code& ec) {
  if (!ec) return ReadOutcome::request;
  if (ec == http::error::end_of_stream || ec == boost::beast::error::timeout ||
      ec == boost::asio::error::operation_aborted) {
    return ReadOutcome::close;
  }
  if (ec == http::error::header_limit || ec == http::error::body_limit || ec == http::error::buffer_overflow) {
    return ReadOutcome::too_large;
  }
  return ReadOutcome::malformed;
}

Route route(const Request& request) {
  Route r;
  const std::string_view path = target_path(sv(request.target()));
  if (boost::beast::websocket::is_upgrade(request)) {
    if (path != "/") {
      r.kind = Route::Kind::websocket_wrong_path;
    } else if (!offers_subprotocol(sv(request[http::field::sec_websocket_protocol]))) {
      r.kind = Route::Kind::websocket_no_subprotocol;
    } else {
      r.kind = Route::Kind::websocket;
      r.token = query_value(sv(request.target()), "token");
    }
    return r;
  }
  if (request.method() != http::verb::get && request.method() != http::verb::head) {
    r.kind = Route::Kind::method_not_allowed;
  } else if (path == "/healthz") {
    r.kind = Route::Kind::healthz;
  } else if (path == "/api/graph") {
    r.kind = Route::Kind::graph;
  } else if (path == "/api/history") {
    route_history(sv(request.target()), r);
  } else {
    for (const WebAsset& a : web_assets()) {
      if (a.path == path) r.asset = &a;
    }
    r.kind = r.asset ? Route::Kind::asset : Route::Kind::not_found;
  }
  return r;
}

std::string url_decode(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(hex_digit(s[i + 1]) * 16 + hex_digit(s[i + 2]));
      i += 2;
    } else if (s[i] == '+') {
      out += ' ';
    } else {
      out += s[i];
    }
  }
  return out;
}

std::string_view target_path(std::string_view target) { return target.substr(0, target.find('?')); }

std::optional<std::string> query_value(std::string_view target, std::string_view key) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == key) return url_decode(eq == std::string_view::npos ? "" : pair.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return std::nullopt;
}

bool offers_subprotocol(std::string_view header) {
  while (!header.empty()) {
    const auto comma = header.find(',');
    std::string_view item = header.substr(0, comma);
    while (!item.empty() && (item.front() == ' ' || item.front() == '\t')) item.remove_prefix(1);
    while (!item.empty() && (item.back() == ' ' || item.back() == '\t')) item.remove_suffix(1);
    if (item == kSubprotocol) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

}  // namespace tipcast::server::http_routes
