// Target "foxglove": one WebSocket message from a Foxglove client (docs/network-api.md#websocket-protocol),
// through protocol::parse_client_message(), the function the server's session reads every
// client message with before acting on it (server/src/monitor_server.cpp).
//
// Input: byte 0 says the frame type (even: text, odd: binary), the rest is the message.
//
// Properties beyond "no crash" (nothing may throw: a throw would end a network thread):
//   - a refusal has a reason, and binary frames are always refused;
//   - every text the session would send back (status messages naming the client's values,
//     parameterValues echoing its id and names) serialises to JSON;
//   - reading the same JSON value written out again gives the same request (the result
//     depends on the JSON, not on its spelling);
//   - subscription ids and channels are the client's numbers, exactly.
#include <string>

#include <nlohmann/json.hpp>

#include "../../server/src/protocol.hpp"
#include "fuzz_target.hpp"

namespace tipcast_fuzz {

namespace {

using tipcast::server::protocol::ClientMessage;
using nlohmann::json;

/// Everything observable of a parsed message, for comparing two.
json summary(const ClientMessage& m) {
  json subs = json::array(), unsubs = json::array(), sets = json::array();
  for (const auto& s : m.subscriptions) subs.push_back({s.id, s.channel, s.error});
  for (const auto& u : m.unsubscriptions) unsubs.push_back({u.id ? json(*u.id) : json(nullptr), u.text});
  for (const auto& a : m.assignments) sets.push_back({a.name, a.value, a.error});
  return {{"op", static_cast<int>(m.op)}, {"error", m.error}, {"subscriptions", subs}, {"unsubscriptions", unsubs},
          {"names", m.names}, {"assignments", sets}, {"id", m.id ? json(*m.id) : json(nullptr)}};
}

void check_replies(const ClientMessage& m) {
  namespace protocol = tipcast::server::protocol;
  using Op = ClientMessage::Op;
  FUZZ_CHECK((m.op == Op::refused) == !m.error.empty());
  std::string out;
  out += protocol::status(2, m.error).dump();
  for (const auto& s : m.subscriptions) out += protocol::status(2, s.error).dump();
  for (const auto& u : m.unsubscriptions) out += protocol::status(2, "unsubscribe: unknown subscription id " + u.text).dump();
  json entries = json::array();
  for (const auto& a : m.assignments) {
    out += protocol::status(2, a.error).dump();
    out += protocol::status(2, "setParameters: unknown parameter '" + a.name + "'").dump();
    out += a.value.dump();
    entries.push_back({{"name", a.name}, {"value", a.value}});
  }
  for (const auto& n : m.names) out += protocol::status(2, "getParameters: unknown parameter '" + n + "'").dump();
  out += protocol::parameter_values(entries, m.id).dump();
  FUZZ_CHECK(!out.empty());
}

}  // namespace

int foxglove(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool text = (data[0] & 1) == 0;
  const std::string_view message(reinterpret_cast<const char*>(data + 1), size - 1);
  const ClientMessage m = tipcast::server::protocol::parse_client_message(message, text);
  if (!text) FUZZ_CHECK(m.op == ClientMessage::Op::refused);
  check_replies(m);
  if (!text) return 0;

  const json j = json::parse(message, nullptr, false);
  if (j.is_discarded()) {
    FUZZ_CHECK(m.op == ClientMessage::Op::refused);
    return 0;
  }
  const ClientMessage again = tipcast::server::protocol::parse_client_message(j.dump(), true);
  FUZZ_CHECK(summary(again) == summary(m));
  if (m.op == ClientMessage::Op::subscribe) {
    const json& list = j["subscriptions"];
    FUZZ_CHECK(list.size() == m.subscriptions.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
      if (!m.subscriptions[i].error.empty()) continue;
      FUZZ_CHECK(list[i]["id"].get<std::uint64_t>() == m.subscriptions[i].id);
      FUZZ_CHECK(list[i]["channelId"].get<std::uint64_t>() == m.subscriptions[i].channel);
    }
  }
  return 0;
}

}  // namespace tipcast_fuzz
