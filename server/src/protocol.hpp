// Foxglove WebSocket protocol v1 messages for tipcast graphs: channels, parameters, frames.
// Pure functions of the graph and the runtime's snapshots, no networking, so they can be
// tested alone.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "tipcast/runtime.hpp"
#include "tipcast/server/monitor.hpp"

namespace tipcast::server::protocol {

/// One advertised channel: a topic of the graph.
struct Channel {
  std::uint32_t id = 0;  ///< topic index + 1
  int topic = -1;
  std::string name;  ///< "/NODE/OUTPUT"
  MessageType type = MessageType::event;
  /// An image channel (type `image`): advertised as foxglove.CompressedImage, its messages are
  /// image_channel.hpp's compressed_image_json(msg, frame_id), not message_to_json.
  bool image = false;
  std::string frame_id;  ///< the publishing node's name ("tipcast" for the runtime's topics)
};

/// Channel ids are topic index + 1 (some clients treat id 0 as "none").
inline std::uint32_t channel_id_of_topic(int topic) { return static_cast<std::uint32_t>(topic) + 1; }

std::vector<Channel> make_channels(const Graph& graph);

nlohmann::json server_info(const std::string& pipeline, const std::string& session_id);
/// Every channel with encoding json and a JSON Schema: schemaName `tipcast.TYPE` and
/// message_json_schema(TYPE), except image channels: `foxglove.CompressedImage` and
/// compressed_image_schema().
nlohmann::json advertise(const std::vector<Channel>& channels);
nlohmann::json status(int level, const std::string& message);

/// "/NODE/PARAM" of a node parameter.
std::string parameter_name(const std::string& node, const std::string& param);

/// Splits "/NODE/PARAM" into node and parameter; nothing when it is not of that form.
struct ParamRef {
  std::string node, param;
};
std::optional<ParamRef> split_parameter_name(std::string_view name);

/// A parameter in parameterValues form: {"name", "value"[, "type": "float64" | "float64_array"]}.
/// Numbers (doubles) carry type float64 so clients keep them floating point.
nlohmann::json parameter_entry(const std::string& name, const ParamSpec& spec, const ParamValue& value);

/// Every parameter of the graph (or those named) as parameterValues entries, from the
/// runtime's snapshot. Unknown names are returned in `unknown`.
nlohmann::json parameter_entries(const Runtime& runtime, const std::vector<std::string>& names,
                                 std::vector<std::string>* unknown);

nlohmann::json parameter_values(nlohmann::json entries, const std::optional<std::string>& id);

/// The 13-byte header of a MessageData frame: opcode 0x01, subscription id (uint32 LE),
/// timestamp in ns (uint64 LE). The payload follows.
std::array<std::uint8_t, 13> message_data_header(std::uint32_t subscription_id, std::uint64_t timestamp_ns);

/// A client's WebSocket message, read but not yet acted on: everything the session checks
/// without looking at its state, in the order it reports it. The session then applies it
/// (known channels, subscription ids in use, parameters, the token) and answers.
struct ClientMessage {
  enum class Op : std::uint8_t {
    refused,  ///< answer `error` with a status (level 2) and do nothing else
    subscribe,
    unsubscribe,
    get_parameters,
    set_parameters,
    subscribe_parameter_updates,
    unsubscribe_parameter_updates,
  };
  Op op = Op::refused;
  std::string error;  ///< refused: why

  /// subscribe: each entry of `subscriptions`, in order; one with an error is refused.
  struct Subscription {
    std::uint32_t id = 0, channel = 0;
    std::string error;
  };
  std::vector<Subscription> subscriptions;
  /// unsubscribe: each entry of `subscriptionIds`; `text` is the entry as JSON, to name it.
  struct Unsubscription {
    std::optional<std::uint32_t> id;
    std::string text;
  };
  std::vector<Unsubscription> unsubscriptions;
  /// get_parameters and (un)subscribe_parameter_updates: `parameterNames` (empty: every one).
  std::vector<std::string> names;
  /// set_parameters: each entry of `parameters`; one with an error has no string name.
  struct Assignment {
    std::string name;
    nlohmann::json value;  ///< null when absent
    std::string error;
  };
  std::vector<Assignment> assignments;
  /// get_parameters and set_parameters: the request's `id`, echoed in the reply.
  std::optional<std::string> id;
};

/// Reads one client message (`text`: a text frame, else a binary one). Never throws.
ClientMessage parse_client_message(std::string_view data, bool text);

/// The JSON of GET /api/graph.
nlohmann::json graph_json(const Runtime& runtime, const ServerStats& stats, const std::string& session_id);

}  // namespace tipcast::server::protocol
